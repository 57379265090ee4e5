//! Validation problems shared by every input format (datasets, obstacle files, scenarios).
//!
//! A `Problem` is one thing wrong with one field: where (a field path such as
//! `obstacles[3].radius_m`, or a line/column), the value found and what was expected. Validators
//! collect all problems of a file before failing, so one run shows every mistake.

use std::fmt;
use std::path::{Path, PathBuf};

/// One validation problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Field path (`obstacles[3].radius_m`) or `line 12` / `line 12, column 5`.
    pub at: String,
    /// The offending value as written (or `missing`).
    pub value: String,
    /// What was expected instead.
    pub expected: String,
}

impl Problem {
    pub fn new(
        at: impl Into<String>,
        value: impl fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        Problem {
            at: at.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.value == MISSING {
            write!(f, "{}: missing, expected {}", self.at, self.expected)
        } else {
            write!(
                f,
                "{}: found {}, expected {}",
                self.at, self.value, self.expected
            )
        }
    }
}

/// The `value` of a [`Problem`] about a field that is not there.
pub const MISSING: &str = "missing";

/// serde_json's message without its own " at line L column C" (the callers print the position
/// once, in front).
pub fn json_message(e: &serde_json::Error) -> String {
    let text = e.to_string();
    match text.rfind(" at line ") {
        Some(i) if text[i..].contains(" column ") => text[..i].to_string(),
        _ => text,
    }
}

/// All problems of one file, reported together.
#[derive(Debug, thiserror::Error)]
pub struct InvalidFile {
    pub path: PathBuf,
    pub problems: Vec<Problem>,
}

impl InvalidFile {
    pub fn new(path: &Path, problems: Vec<Problem>) -> Self {
        InvalidFile {
            path: path.to_path_buf(),
            problems,
        }
    }
}

impl fmt::Display for InvalidFile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.problems.len();
        write!(
            f,
            "{}: {} problem{}",
            self.path.display(),
            n,
            if n == 1 { "" } else { "s" }
        )?;
        for p in &self.problems {
            write!(f, "\n  {}: {}", self.path.display(), p)?;
        }
        Ok(())
    }
}

/// Formats a float for messages without noise (`0.2`, not `0.20000000298`).
pub fn num(x: f64) -> String {
    format!("{x}")
}
