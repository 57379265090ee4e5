//! `bench run SCENARIO`: a scenario all the way to a report (see `pipeline::run`).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;

use crate::model::ModelName;
use crate::pipeline::progress::Progress;
use crate::pipeline::run::{RunRequest, run as run_pipeline};
use crate::train::Preset;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (scenarios/<name>.json); its `real` field names the paired real scene.
    pub scenario: PathBuf,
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
    /// Report directory [default: reports/<scenario name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Recompute every stage instead of reusing its cache (the synthetic dataset, the runs of
    /// this config and data, the evaluations).
    #[arg(long)]
    pub fresh: bool,
    /// Where training runs and the evaluation cache live.
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    /// The real dataset (name under datasets/ or a directory).
    #[arg(long, default_value = "eth_ucy")]
    pub real_dataset: String,
    /// The synthetic dataset directory [default: datasets/synthetic/<scenario name>].
    #[arg(long)]
    pub synthetic: Option<PathBuf>,
    /// Jobs side by side (0: one per core). The numbers do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Seed of the learned models' sampled rollouts.
    #[arg(long, default_value_t = 0)]
    pub sample_seed: u64,
    /// Run a scenario larger than the size limits (steps, agent-steps, grid cells, memory;
    /// `bench validate` prints the estimate).
    #[arg(long)]
    pub allow_large: bool,
    /// Draws of the synthetic crowd: the scenario's seed and the N − 1 after it, each simulated,
    /// trained on and tested; the report adds every model's ADE over the draws (median, range,
    /// draws below constant velocity). One draw is one sample of the crowd.
    #[arg(long, default_value_t = 1)]
    pub seeds: usize,
}

pub fn run(a: RunArgs) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let req = RunRequest {
        scenario: a.scenario,
        preset: a.preset,
        models: a.models,
        out: a.out,
        runs: a.runs,
        real_dataset: a.real_dataset,
        synthetic_dir: a.synthetic,
        fresh: a.fresh,
        workers: a.jobs,
        sample_seed: a.sample_seed,
        allow_large: a.allow_large,
        seeds: a.seeds,
    };
    let progress = Progress::new(true);
    let mut outcome = run_pipeline(&req, &progress)?;
    let t0 = Instant::now();
    crate::report::run::write(&outcome.out, &mut outcome.report, &outcome.figures)?;
    progress.line(format!(
        "[6/6] report: wrote {} ({} figures, {:.1} s); total {:.1} s",
        outcome.out.join("report.md").display(),
        outcome.report.figures.len(),
        t0.elapsed().as_secs_f64(),
        started.elapsed().as_secs_f64()
    ));
    Ok(ExitCode::SUCCESS)
}
