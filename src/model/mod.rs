//! Predictors (stage: `Window` → `WindowPrediction`).
//!
//! The non-learned baselines live in `baselines`; the learned graph forecasters (burn) in
//! `backend` (the one file naming the burn backend), `batch` (windows → tensors with masks),
//! `lstm`, `interaction` (the aggregators), `forecaster` and `predict` (rollouts → plain
//! arrays). Every model is named by [`ModelName`].

pub mod backend;
pub mod baselines;
pub mod batch;
pub mod ensemble;
pub mod forecaster;
pub mod input_scale;
pub mod interaction;
pub mod lstm;
pub mod param_ids;
pub mod predict;
pub mod sampled;
pub mod sampling;

pub use forecaster::{Aggregator, Forecaster, ForecasterConfig, Head};
pub use input_scale::InputScale;

/// Errors of the model layer.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error(
        "{recording}: frame {frame}, pedestrian {ped}: position {value} is not finite; expected finite metres (NaN or infinite input is refused before it reaches a model)"
    )]
    NonFinite {
        recording: String,
        frame: i64,
        ped: i64,
        value: String,
    },
    #[error("window refers to recording #{0}, which is not in the list given")]
    NoRecording(usize),
    #[error(
        "`{0}` is a learned model: it needs a checkpoint (`--checkpoint DIR`) or `bench train`"
    )]
    Learned(&'static str),
    #[error("reading a tensor back: {0}")]
    Tensor(String),
    #[error("`{0}` is not a learned model; it needs no training")]
    NotLearned(&'static str),
}

use crate::data::WindowPrediction;
impl ModelError {
    /// Whether the user's input is at fault (exit code 2: non-finite data, a model name used
    /// the wrong way) rather than the run (exit code 1: a tensor that could not be read back).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            ModelError::NonFinite { .. } | ModelError::Learned(_) | ModelError::NotLearned(_)
        )
    }
}

use crate::data::{Protocol, Recording, Window};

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
    /// Structural-RNN: graph forecaster, sum aggregator, no obstacles.
    Srnn,
    /// Social Attention: graph forecaster, scaled dot-product attention, no obstacles.
    #[value(name = "social_attention")]
    SocialAttention,
    /// H-H: graph forecaster, multi-node attention, no obstacles (the paper).
    Hh,
    /// H-H-O: graph forecaster, multi-node attention with obstacle edges (the paper).
    Hho,
    /// H-H with a constant-velocity origin: the head predicts the change from the last
    /// displacement (untrained, it is CVM).
    #[value(name = "hh_cv")]
    HhCv,
    /// H-H-O with a constant-velocity origin.
    #[value(name = "hho_cv")]
    HhoCv,
}

impl ModelName {
    pub fn name(self) -> &'static str {
        match self {
            ModelName::Cvm => "cvm",
            ModelName::Linear => "linear",
            ModelName::Srnn => "srnn",
            ModelName::SocialAttention => "social_attention",
            ModelName::Hh => "hh",
            ModelName::Hho => "hho",
            ModelName::HhCv => "hh_cv",
            ModelName::HhoCv => "hho_cv",
        }
    }

    /// The models of `bench table` by default, in the table's order (the constant-velocity-origin
    /// variants are opt-in, see [`ModelName::EVERY`]).
    pub const ALL: [ModelName; 6] = [
        ModelName::Srnn,
        ModelName::SocialAttention,
        ModelName::Hh,
        ModelName::Hho,
        ModelName::Cvm,
        ModelName::Linear,
    ];

    /// Every model `bench` knows.
    pub const EVERY: [ModelName; 8] = [
        ModelName::Srnn,
        ModelName::SocialAttention,
        ModelName::Hh,
        ModelName::Hho,
        ModelName::HhCv,
        ModelName::HhoCv,
        ModelName::Cvm,
        ModelName::Linear,
    ];

    /// The aggregator and obstacle edges of a learned model; `None` for a baseline.
    pub fn graph(self) -> Option<(Aggregator, bool)> {
        match self {
            ModelName::Cvm | ModelName::Linear => None,
            ModelName::Srnn => Some((Aggregator::Sum, false)),
            ModelName::SocialAttention => Some((Aggregator::Dot, false)),
            ModelName::Hh => Some((Aggregator::Multinode, false)),
            ModelName::Hho | ModelName::HhoCv => Some((Aggregator::Multinode, true)),
            ModelName::HhCv => Some((Aggregator::Multinode, false)),
        }
    }

    /// What a learned model's head mean is measured from.
    pub fn head(self) -> Head {
        match self {
            ModelName::HhCv | ModelName::HhoCv => Head::CvOrigin,
            _ => Head::Displacement,
        }
    }

    pub fn is_learned(self) -> bool {
        self.graph().is_some()
    }
}

/// Predicts every window with a non-learned model (a learned one is an error).
pub fn predict_baseline(
    model: ModelName,
    _recs: &[Recording],
    windows: &[Window],
    protocol: &Protocol,
) -> Result<Vec<WindowPrediction>, ModelError> {
    let f = match model {
        ModelName::Cvm => baselines::constant_velocity,
        ModelName::Linear => baselines::linear_fit,
        learned => return Err(ModelError::Learned(learned.name())),
    };
    Ok(windows
        .iter()
        .map(|w| baselines::predict_window(w, protocol, f))
        .collect())
}
