//! `bench stress FAMILY`: the obstacle-awareness stress test (see `pipeline::stress`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::model::ModelName;
use crate::pipeline::progress::Progress;
use crate::pipeline::stress::{StressRequest, stress};
use crate::train::Preset;

#[derive(Debug, Args)]
pub struct StressArgs {
    /// A folder of scenario files, or the path prefix they share
    /// (`scenarios/stress/density` → `scenarios/stress/density*.json`), one file per level.
    pub family: PathBuf,
    /// Training preset of the learned models (and the evaluation settings that go with it).
    #[arg(long, value_enum, default_value = "default")]
    pub preset: Preset,
    /// Models, comma-separated.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "hh,hho,cvm,linear"
    )]
    pub models: Vec<ModelName>,
    /// Report directory [default: reports/stress_<family>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Recompute every stage instead of reusing its cache.
    #[arg(long)]
    pub fresh: bool,
    /// Where training runs and the evaluation cache live.
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    /// Where the levels' synthetic datasets go.
    #[arg(long, default_value = "datasets/synthetic")]
    pub synthetic: PathBuf,
    /// Jobs side by side (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Seed of the learned models' sampled rollouts.
    #[arg(long, default_value_t = 0)]
    pub sample_seed: u64,
}

pub fn run(a: StressArgs) -> anyhow::Result<ExitCode> {
    let req = StressRequest {
        family: a.family,
        preset: a.preset,
        models: a.models,
        out: a.out,
        runs: a.runs,
        synthetic_root: a.synthetic,
        fresh: a.fresh,
        workers: a.jobs,
        sample_seed: a.sample_seed,
    };
    let progress = Progress::new(true);
    let (mut report, out) = stress(&req, &progress)?;
    crate::report::stress::write(&out, &mut report)?;
    for t in report.target_lines() {
        progress.line(t);
    }
    progress.line(format!("wrote {}", out.join("stress.md").display()));
    if report.failures.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        for f in &report.failures {
            eprintln!("error: level failed: {f}");
        }
        eprintln!(
            "{} failure{} (the other levels are in the report)",
            report.failures.len(),
            if report.failures.len() == 1 { "" } else { "s" }
        );
        Ok(ExitCode::from(1))
    }
}
