//! `bench simulate SCENARIO [--out DIR]`: run a scenario and write its synthetic dataset.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::pipeline::progress::Progress;
use crate::pipeline::simulate::{SimStatus, default_dir, ensure_dataset, summary_lines};
use crate::scenario::{limits_of, load_scenario_with};

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scenario file (scenarios/<name>.json).
    pub scenario: PathBuf,
    /// Output dataset directory [default: datasets/synthetic/<name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run a scenario larger than the size limits (steps, agent-steps, grid cells, memory;
    /// `bench validate` prints the estimate).
    #[arg(long)]
    pub allow_large: bool,
}

pub fn run(a: SimulateArgs) -> anyhow::Result<ExitCode> {
    let sc = load_scenario_with(&a.scenario, &limits_of(a.allow_large))?;
    let out_dir = a.out.clone().unwrap_or_else(|| default_dir(&sc));
    if !crate::sim::dataset::replaceable(&out_dir) {
        return Err(super::UsageError(format!(
            "--out {}: is not a directory `bench simulate` may replace (it exists and is neither empty nor a synthetic dataset whose dataset.json names bench simulate as its generator, or it has no name); expected a new directory or an earlier synthetic dataset",
            out_dir.display()
        ))
        .into());
    }
    let progress = Progress::new(true);
    let (_, status) = ensure_dataset(&sc, &out_dir, true, &progress)?;
    if let SimStatus::Simulated {
        setup_s,
        loop_s,
        output,
    } = status
    {
        for l in summary_lines(&sc.name, &output.stats, setup_s, loop_s, &output) {
            eprintln!("{l}");
        }
        eprintln!(
            "wrote {} ({} rows, {} pedestrians)",
            out_dir.display(),
            output.recording.rows.len(),
            output.recording.num_peds()
        );
    }
    Ok(ExitCode::SUCCESS)
}
