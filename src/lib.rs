//! crowdbench: a benchmark harness for obstacle-aware pedestrian trajectory prediction.
//!
//! The pipeline, one stage per module, each consuming the previous stage's type:
//!
//! ```text
//! scenarios/<name>.json ─scenario (parse + validate)─► Scenario ─sim (rapier2d)─► Recording
//! datasets/<name>/ (4-column files + obstacles JSON) ─data─► Recording
//! Recording ─data::windows (SGAN rule, 8 obs + 12 pred)─► Window[]
//! Window[] (train/val) ─train (teacher-forced NLL, Adam; burn)─► checkpoint directory
//! Window[] ─model (cvm | linear | srnn | social_attention | hh | hho)─► WindowPrediction (plain arrays)
//! Window[] + WindowPrediction[] ─eval─► ScoreRow (ADE/FDE, Trajnet++ collisions, obstacles)
//! real Recording[] ─calibrate (measure, then fit by simulating)─► ScenarioSpec (scenarios/calibrated/)
//! ```
//!
//! `geometry` holds the obstacle shapes (parry2d) every stage shares.

pub mod calibrate;
pub mod cli;
pub mod data;
pub mod error;
pub mod eval;
pub mod fsutil;
pub mod geometry;
pub mod machine;
pub mod model;
pub mod parallel;
pub mod pipeline;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod train;

/// The crate version written into every output.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
