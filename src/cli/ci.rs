//! `bench ci`: every shipped scenario through `bench run`, every stress family through
//! `bench stress`, at the `quick` preset, and the gates of `reports/ci/gates.json`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::model::ModelName;
use crate::pipeline::ci::{CiRequest, ci, record_gates, shipped_scenarios};
use crate::pipeline::progress::Progress;
use crate::train::Preset;

#[derive(Debug, Args)]
pub struct CiArgs {
    /// Training preset of every run.
    #[arg(long, value_enum, default_value = "quick")]
    pub preset: Preset,
    /// Models, comma-separated.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "hh,hho,cvm,linear"
    )]
    pub models: Vec<ModelName>,
    /// Scenario files [default: scenarios/*.json].
    #[arg(long, value_delimiter = ',')]
    pub scenarios: Option<Vec<PathBuf>>,
    /// Stress families [default: scenarios/stress/density, scenarios/stress/aware].
    #[arg(long, value_delimiter = ',')]
    pub families: Option<Vec<PathBuf>>,
    /// Where the summary and the per-run reports go.
    #[arg(long, default_value = "reports/ci")]
    pub out: PathBuf,
    /// The gates file [default: <out>/gates.json].
    #[arg(long)]
    pub gates: Option<PathBuf>,
    /// Check no gates (the summary is still written).
    #[arg(long)]
    pub no_gates: bool,
    /// Write a gates file from this run's measurements (for a change that moves the numbers on
    /// purpose) instead of checking the gates.
    #[arg(long)]
    pub record_gates: Option<PathBuf>,
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    #[arg(long, default_value = "datasets/synthetic")]
    pub synthetic: PathBuf,
    #[arg(long, default_value = "eth_ucy")]
    pub real_dataset: String,
    /// Jobs side by side (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
}

pub fn run(a: CiArgs) -> anyhow::Result<ExitCode> {
    let gates = if a.no_gates || a.record_gates.is_some() {
        None
    } else {
        Some(a.gates.clone().unwrap_or_else(|| a.out.join("gates.json")))
    };
    let req = CiRequest {
        preset: a.preset,
        models: a.models,
        scenarios: a
            .scenarios
            .unwrap_or_else(|| shipped_scenarios(std::path::Path::new("scenarios"))),
        families: a.families.unwrap_or_else(|| {
            vec![
                PathBuf::from("scenarios/stress/density"),
                PathBuf::from("scenarios/stress/aware"),
            ]
        }),
        out: a.out.clone(),
        gates,
        runs: a.runs,
        synthetic_root: a.synthetic,
        real_dataset: a.real_dataset,
        workers: a.jobs,
    };
    let progress = Progress::new(true);
    let summary = ci(&req, &progress)?;
    crate::report::ci::write(&a.out, &summary)?;
    if let Some(path) = &a.record_gates {
        let g = record_gates(&summary, 0.05, 0.05);
        let text = serde_json::to_string_pretty(&g)? + "\n";
        crate::fsutil::write_atomic(path, text.as_bytes())?;
        eprintln!("recorded the gates of this run in {}", path.display());
    }
    let failed: Vec<_> = summary.gates.iter().filter(|g| !g.passed).collect();
    eprintln!(
        "wrote {} ({} of {} gates passed, {} failed runs; {:.1} s)",
        a.out.join("summary.md").display(),
        summary.gates.len() - failed.len(),
        summary.gates.len(),
        summary.failures.len(),
        summary.wall_s
    );
    for g in &failed {
        eprintln!("error: gate failed: {}", g.line());
    }
    for f in &summary.failures {
        eprintln!("error: {f}");
    }
    if failed.is_empty() && summary.failures.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        Ok(ExitCode::from(1))
    }
}
