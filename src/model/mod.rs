//! Predictors (stage: `Window` → `WindowPrediction`).
//!
//! The non-learned baselines live in `baselines`; the learned graph forecasters arrive with
//! burn. Every model is named by [`ModelName`].

pub mod baselines;

use crate::data::{Protocol, Recording, Window};
use crate::eval::WindowPrediction;

/// The models `bench` knows by name.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum ModelName {
    /// Constant velocity (last observed step).
    Cvm,
    /// Linear least-squares fit of the observed positions.
    Linear,
}

impl ModelName {
    pub fn name(self) -> &'static str {
        match self {
            ModelName::Cvm => "cvm",
            ModelName::Linear => "linear",
        }
    }
}

/// Predicts every window with a non-learned model.
pub fn predict_baseline(
    model: ModelName,
    _recs: &[Recording],
    windows: &[Window],
    protocol: &Protocol,
) -> Vec<WindowPrediction> {
    let f = match model {
        ModelName::Cvm => baselines::constant_velocity,
        ModelName::Linear => baselines::linear_fit,
    };
    windows
        .iter()
        .map(|w| baselines::predict_window(w, protocol, f))
        .collect()
}
