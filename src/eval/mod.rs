//! Evaluation (stage: `Window` + `WindowPrediction` → `ScoreRow`). Never depends on burn:
//! predictions arrive as plain arrays.

pub mod metrics;
pub mod score;
pub mod trajnet;

pub use metrics::PedCollisionRule;
pub use score::{CRITICAL_RULE, MetricConfig, SampledScores, ScoreRow, Tally, average_row, score};
