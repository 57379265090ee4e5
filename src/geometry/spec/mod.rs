//! The JSON obstacle format, shared by the real scenes (`datasets/eth_ucy/obstacles/*.json`),
//! synthetic datasets and scenario files.
//!
//! ```json
//! {"description": "hotel, world frame of biwi_hotel.txt (metres)",
//!  "obstacles": [
//!    {"kind": "lamp_post", "label": "lamp", "center": [-0.82, -1.76], "radius_m": 0.15},
//!    {"kind": "tree", "center": [-0.86, 1.92], "radius_m": 0.2},
//!    {"kind": "bench", "center": [-0.99, -8.9], "size_m": [2.3, 0.6], "angle_deg": 92.0},
//!    {"kind": "wall", "points": [[0, 0], [10, 0]]},
//!    {"kind": "building", "points": [[0, 8], [9, 8], [9, 13], [0, 13]]},
//!    {"kind": "car", "points": [[1, 0], [6, 0], [6, 2], [1, 2]]},
//!    {"kind": "shop_entrance", "points": [[0, 8], [9, 8]], "door_at_m": 4.0, "door_width_m": 1.5}
//!  ]}
//! ```
//!
//! Which fields a kind takes:
//! - `lamp_post`, `tree`: `center`, `radius_m` (a disc);
//! - `bench`: `center`, `size_m` = [length, depth], `angle_deg` (of the length axis from +x;
//!   default 0) (a rotated rectangle);
//! - `wall`: `points`, an open chain of ≥ 2 points;
//! - `building`, `car`: `points`, a simple polygon of ≥ 3 points (closed implicitly, any
//!   orientation, may be non-convex);
//! - `shop_entrance`: `points`, the wall line (≥ 2 points; `closed: true` closes it into a
//!   building outline), with a door gap of `door_width_m` centred `door_at_m` metres along the
//!   line from its first point. The wall collides; the door is a gap agents use as origin and
//!   destination; the inside of a closed outline is the shop, not an obstacle.
//!
//! `label` (free text) and `note` (curation remarks) are optional on every kind.
//!
//! The module by concern: the serde types and loading here; [`fields`] the field checks
//! (finite, positive, points, chains; shared with the scenario validator); [`kinds`] the checks
//! of each kind; [`polyline`] arc-length helpers and the simple-polygon test.

pub mod fields;
pub mod kinds;
pub mod polyline;
#[cfg(test)]
mod tests;

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::obstacle::{Obstacle, ObstacleKind};
use crate::error::{InvalidFile, Problem};

pub use kinds::validate_obstacle;

/// One obstacle as written in JSON (unvalidated).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    pub kind: ObstacleKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// Disc or bench centre, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 2]>,
    /// Disc radius, metres (lamp_post, tree).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    /// Bench [length, depth], metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_m: Option<[f64; 2]>,
    /// Bench rotation of its length axis from +x, degrees counter-clockwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
    /// Wall chain, polygon vertices or shop-entrance wall line, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f64; 2]>>,
    /// shop_entrance only: close the wall line into a building outline.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closed: Option<bool>,
    /// shop_entrance only: distance of the door centre along the wall line from its first point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub door_at_m: Option<f64>,
    /// shop_entrance only: width of the door gap, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub door_width_m: Option<f64>,
    /// Free-text remark (where the shape came from, how it was curated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// An obstacle file: a description and the obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstacleFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    pub obstacles: Vec<ObstacleSpec>,
}

/// Errors from loading an obstacle file.
#[derive(Debug, thiserror::Error)]
pub enum ObstacleError {
    /// The OS error is printed once, in the message (it is not also the error's source).
    #[error("{path}: cannot read: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error("{path}: line {line}, column {column}: {message}")]
    Parse {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error(transparent)]
    Invalid(#[from] InvalidFile),
}

/// Validates a list of obstacles; field paths are `{prefix}[i]`.
pub fn validate_obstacles(
    prefix: &str,
    specs: &[ObstacleSpec],
    problems: &mut Vec<Problem>,
) -> Vec<Obstacle> {
    specs
        .iter()
        .enumerate()
        .filter_map(|(i, s)| validate_obstacle(&format!("{prefix}[{i}]"), s, problems))
        .collect()
}

/// Parses JSON text with serde_json's line/column in the error.
pub fn parse_json<T: serde::de::DeserializeOwned>(
    path: &Path,
    text: &str,
) -> Result<T, ObstacleError> {
    serde_json::from_str(text.trim_start_matches('\u{feff}')).map_err(|e| ObstacleError::Parse {
        path: path.display().to_string(),
        line: e.line(),
        column: e.column(),
        message: crate::error::json_message(&e),
    })
}

/// Loads and validates an obstacle file.
pub fn load_obstacles(path: &Path) -> Result<Vec<Obstacle>, ObstacleError> {
    let text = std::fs::read_to_string(path).map_err(|cause| ObstacleError::Io {
        path: path.display().to_string(),
        cause,
    })?;
    parse_obstacles(path, &text)
}

/// Parses and validates the text of an obstacle file (`path` names it in messages).
pub fn parse_obstacles(path: &Path, text: &str) -> Result<Vec<Obstacle>, ObstacleError> {
    let file: ObstacleFile = parse_json(path, text)?;
    let mut problems = Vec::new();
    let obstacles = validate_obstacles("obstacles", &file.obstacles, &mut problems);
    if problems.is_empty() {
        Ok(obstacles)
    } else {
        Err(InvalidFile::new(path, problems).into())
    }
}
