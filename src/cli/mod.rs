//! The subcommands of `bench`, one file each. `anyhow` lives only here.

pub mod calibrate;
pub mod ci;
pub mod eval;
pub mod obstacles;
pub mod run;
pub mod simulate;
pub mod stats;
pub mod stress;
pub mod table;
pub mod train;
pub mod validate;

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// crowdbench: obstacle-aware pedestrian trajectory prediction benchmark.
#[derive(Debug, Parser)]
#[command(name = "bench", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Evaluate a model on a dataset's test split and print the benchmark table.
    Eval(eval::EvalArgs),
    /// Measure how well a dataset's obstacles fit its ground-truth tracks.
    Obstacles(obstacles::ObstaclesArgs),
    /// Train a learned model (srnn, social_attention, hh, hho, hh_cv, hho_cv) on a scene's leave-one-out split.
    Train(train::TrainArgs),
    /// Train what is missing and write the paper's Table 1 for our runs (Markdown and JSON).
    Table(table::TableArgs),
    /// A scenario all the way to a report: simulate, train on synthetic and real, evaluate both
    /// ways, compare the crowds, write reports/<name>/.
    Run(run::RunArgs),
    /// Obstacle-awareness stress test: every model on every level of a scenario family.
    Stress(stress::StressArgs),
    /// CI: every shipped scenario and stress family at `quick`, the summary, the gates.
    Ci(ci::CiArgs),
    /// Simulate a scenario and write its synthetic dataset.
    Simulate(simulate::SimulateArgs),
    /// Check scenario files without running them.
    Validate(validate::ValidateArgs),
    /// Crowd statistics of a dataset scene, or two side by side with their distances.
    Stats(stats::StatsArgs),
    /// Fit a scenario to a real scene (flows, speeds, stops, noise) and write it.
    Calibrate(calibrate::CalibrateArgs),
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Eval(a) => eval::run(a),
        Command::Obstacles(a) => obstacles::run(a),
        Command::Train(a) => train::run(a),
        Command::Table(a) => table::run(a),
        Command::Run(a) => run::run(a),
        Command::Stress(a) => stress::run(a),
        Command::Ci(a) => ci::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Validate(a) => validate::run(a),
        Command::Stats(a) => stats::run(a),
        Command::Calibrate(a) => calibrate::run(a),
    }
}

/// The lines `bench` prints for an error: the error, then each cause that says something the
/// line before did not. An error whose message already quotes its source (thiserror's
/// `#[error("…: {0}")]` with `#[from]`) would otherwise print the same text twice, once as
/// the error and once as its cause.
pub fn error_lines(err: &anyhow::Error) -> Vec<String> {
    let mut lines = vec![format!("error: {err}")];
    let mut before = err.to_string();
    for cause in err.chain().skip(1) {
        let text = cause.to_string();
        if !before.contains(&text) {
            lines.push(format!("  caused by: {text}"));
        }
        before = text;
    }
    lines
}

/// Exit code for an error: 2 when the input was bad (a dataset, obstacle or scenario file, a
/// usage mistake), 1 otherwise.
pub fn exit_code(err: &anyhow::Error) -> u8 {
    let bad_input = err.chain().any(|c| {
        c.is::<crate::data::DataError>()
            || c.is::<crate::geometry::ObstacleError>()
            || c.is::<crate::error::InvalidFile>()
            || c.is::<crate::scenario::ScenarioError>()
            || c.is::<UsageError>()
            || c.downcast_ref::<crate::calibrate::CalibrateError>()
                .is_some_and(crate::calibrate::CalibrateError::is_bad_input)
            || c.downcast_ref::<crate::model::ModelError>()
                .is_some_and(crate::model::ModelError::is_bad_input)
            || c.downcast_ref::<crate::pipeline::PipelineError>()
                .is_some_and(crate::pipeline::PipelineError::is_bad_input)
            || c.downcast_ref::<crate::report::ReportError>()
                .is_some_and(crate::report::ReportError::is_bad_input)
            || c.downcast_ref::<crate::train::TrainError>()
                .is_some_and(crate::train::TrainError::is_bad_input)
    });
    if bad_input { 2 } else { 1 }
}

/// Standard output could not be written: a closed pipe (`bench eval | head`: the program stops
/// quietly with exit code 0, as ripgrep does) or a full disk (`> /dev/full`: an error, exit 1).
#[derive(Debug, thiserror::Error)]
#[error("writing to standard output: {0}")]
pub struct StdoutError(pub std::io::Error);

impl StdoutError {
    pub fn is_closed_pipe(&self) -> bool {
        self.0.kind() == std::io::ErrorKind::BrokenPipe
    }
}

/// Writes `text` to standard output (flushed), turning a failure into a [`StdoutError`].
pub fn write_stdout(text: &str) -> Result<(), StdoutError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(StdoutError)
}

/// `println!` that returns a [`StdoutError`] instead of panicking.
macro_rules! outln {
    ($($t:tt)*) => {
        $crate::cli::write_stdout(&(format!($($t)*) + "\n"))?
    };
}
pub(crate) use outln;

/// `print!` that returns a [`StdoutError`] instead of panicking.
macro_rules! out {
    ($($t:tt)*) => {
        $crate::cli::write_stdout(&format!($($t)*))?
    };
}
pub(crate) use out;

/// A command-line value that parses but makes no sense (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// `value` if it is at least 1, else the usage error naming `flag` and `what` was expected.
pub(crate) fn at_least_one(flag: &str, value: usize, what: &str) -> Result<usize, UsageError> {
    if value == 0 {
        return Err(UsageError(format!(
            "{flag}: found 0, expected at least {what}"
        )));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::error_lines;

    #[derive(Debug, thiserror::Error)]
    #[error("the scenario is invalid: {0}")]
    struct Quoting(#[from] std::io::Error);

    #[test]
    fn a_cause_the_error_already_quotes_is_printed_once() {
        let io = std::io::Error::other("line 3: bad field");
        let err = anyhow::Error::from(Quoting(io)).context("calibrating hotel");
        assert_eq!(
            error_lines(&err),
            [
                "error: calibrating hotel",
                "  caused by: the scenario is invalid: line 3: bad field"
            ]
        );
        // A cause that says something new is kept.
        let err = anyhow::Error::from(std::io::Error::other("no such file")).context("reading a");
        assert_eq!(
            error_lines(&err),
            ["error: reading a", "  caused by: no such file"]
        );
    }
}
