//! Reports (stage: score rows, runs and crowd statistics → a typed report → files).
//!
//! Every report is a typed value ([`run::RunReport`], [`table::TableReport`]) serialised to JSON
//! and rendered to Markdown and figures from the same value, so the JSON and the text cannot
//! disagree. [`text`] renders the terminal tables, [`rules`] the metric rules written beside
//! every table, [`figures`] the plotters figures, [`output`] writes a report directory
//! atomically.

pub mod ci;
pub mod figures;
pub mod output;
pub mod rules;
pub mod run;
pub mod stress;
pub mod table;
pub mod text;

use std::path::{Path, PathBuf};

/// Errors writing a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    #[error("drawing {figure}: {message}")]
    Draw { figure: String, message: String },
    /// The output path holds something this tool did not write (it is never replaced).
    #[error("{path}: {message}")]
    Occupied { path: PathBuf, message: String },
    #[error("{path}: cannot encode the report: {message}")]
    Encode { path: PathBuf, message: String },
}

impl ReportError {
    pub fn io(path: &Path, e: &std::io::Error) -> ReportError {
        ReportError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }

    /// Whether the user's input is at fault (an output path that cannot be used).
    pub fn is_bad_input(&self) -> bool {
        matches!(self, ReportError::Occupied { .. })
    }
}

/// `v` with `digits` decimals, or `–` when missing.
pub fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}"))
        .unwrap_or_else(|| "–".into())
}

/// `ade/fde` with two decimals, or `–`.
pub fn pair(a: Option<f64>, f: Option<f64>) -> String {
    match (a, f) {
        (Some(a), Some(f)) => format!("{a:.2}/{f:.2}"),
        _ => "–".into(),
    }
}
