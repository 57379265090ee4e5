//! Obstacles as parry2d shapes (stage: scene geometry).
//!
//! `spec` reads the JSON obstacle format into validated [`Obstacle`]s; `obstacle` holds the
//! shapes and the queries every later stage uses (inside, nearest point, swept disc).

pub mod obstacle;
pub mod spec;

pub use obstacle::{Door, Geometry, Obstacle, ObstacleKind, Point};

/// Euclidean distance between two points, metres (the one the metrics, the crowd statistics
/// and the calibration share).
pub fn dist(a: Point, b: Point) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}
pub use spec::{ObstacleError, ObstacleFile, ObstacleSpec, load_obstacles};
