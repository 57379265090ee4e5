//! What a predictor produces for one window, as plain arrays: the data the model stage hands to
//! the metrics (which never see a tensor).

use crate::geometry::Point;

/// A model's output for one window.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowPrediction {
    /// Point prediction per agent (window order): `pred` future positions.
    pub mean: Vec<Vec<Point>>,
    /// Optional samples per agent: `samples[agent][k]` is one future of `pred` positions.
    pub samples: Option<Vec<Vec<Vec<Point>>>>,
}

/// The point predictions of a whole window set: `[window][agent][step]`.
pub type PointPredictions = Vec<Vec<Vec<Point>>>;
