//! The data layer (stage: files → `Recording` → `Window`).
//!
//! `ethucy` reads and writes the 4-column trajectory format, `dataset` opens a dataset
//! directory (card, splits, obstacles), `windows` cuts recordings into the 8 + 12 windows of the
//! SGAN rule.

pub mod dataset;
pub mod ethucy;
pub mod obstacle_fit;
pub mod prediction;
pub mod recording;
pub mod stats;
pub mod window_set;
pub mod windows;

pub use dataset::{Dataset, DatasetCard, Part};
pub use prediction::WindowPrediction;
pub use recording::{Provenance, Recording, Row};
pub use window_set::WindowSet;
pub use windows::{AgentTrack, PartialTrack, Protocol, Window, windows, windows_of};

/// Errors of the data layer; each names the file and, where there is one, the line or field.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The OS error is printed once, in the message (it is not also the error's source).
    #[error("{path}: cannot read: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error("{path}: cannot write: {cause}")]
    Write { path: String, cause: std::io::Error },
    #[error("{path}:{line}: {message}")]
    Parse {
        path: String,
        line: usize,
        message: String,
    },
    #[error("{path}: line {line}, column {column}: {message}")]
    Json {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: {field}: {}, expected {expected}", if value == crate::error::MISSING { "missing".to_string() } else { format!("found {value}") })]
    Invalid {
        path: String,
        field: String,
        value: String,
        expected: String,
    },
    #[error("{path}: empty: no trajectory rows; expected at least one `frame_id ped_id x y` line")]
    Empty { path: String },
    #[error(
        "no dataset `{name}`: none of {} exists; expected a dataset name under datasets/ or a directory with a dataset.json", tried.join(", ")
    )]
    NoDataset { name: String, tried: Vec<String> },
    #[error("{dataset}: no scene `{scene}`; expected one of {}", known.join(", "))]
    NoScene {
        dataset: String,
        scene: String,
        known: Vec<String>,
    },
    #[error(transparent)]
    Obstacles(#[from] crate::geometry::ObstacleError),
}
