//! Obstacles as parry2d shapes (stage: scene geometry).
//!
//! `spec` reads the JSON obstacle format into validated [`Obstacle`]s; `obstacle` holds the
//! shapes and the queries every later stage uses (inside, nearest point, swept disc).

pub mod obstacle;
pub mod spec;

pub use obstacle::{Door, Geometry, Obstacle, ObstacleKind, Point};
pub use spec::{ObstacleError, ObstacleFile, ObstacleSpec, load_obstacles};
