//! `bench validate FILE...`: check scenario files without running them.

use super::outln;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::scenario::load_scenario;

#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Scenario files to check.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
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
        match load_scenario(f) {
            Ok(sc) => outln!(
                "{}: ok ({}, {} obstacles, {} flows)",
                f.display(),
                sc.name,
                sc.obstacles.len(),
                sc.flows.len()
            ),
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
