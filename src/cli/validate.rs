//! `bench validate FILE...`: check scenario files without running them.

use super::outln;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::scenario::limits::estimate;
use crate::scenario::{limits_of, load_scenario_with};

#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Scenario files to check.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Accept scenarios larger than the size limits (steps, agent-steps, grid cells, memory).
    #[arg(long)]
    pub allow_large: bool,
}

/// Checks every file, printing each one's problems; exit 2 if any file is invalid.
pub fn run(a: ValidateArgs) -> anyhow::Result<ExitCode> {
    let mut bad = 0;
    for f in &a.files {
        // `scenarios/*.json` also matches the committed JSON Schema of the format.
        if f.to_string_lossy().ends_with(".schema.json") {
            outln!(
                "{}: skipped (the JSON Schema of the format, not a scenario)",
                f.display()
            );
            continue;
        }
        match load_scenario_with(f, &limits_of(a.allow_large)) {
            Ok(sc) => {
                let e = estimate(&sc);
                outln!(
                    "{}: ok ({}, {} obstacles, {} flows; about {} steps, {:.2e} agent-steps, {:.1} MB)",
                    f.display(),
                    sc.name,
                    sc.obstacles.len(),
                    sc.flows.len(),
                    e.steps,
                    e.agent_steps,
                    e.memory_bytes / 1e6
                )
            }
            Err(e) => {
                bad += 1;
                eprintln!("error: {e}");
            }
        }
    }
    if bad > 0 {
        eprintln!("{bad} of {} files invalid", a.files.len());
        Ok(ExitCode::from(2))
    } else {
        Ok(ExitCode::SUCCESS)
    }
}
