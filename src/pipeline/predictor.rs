//! A predictor: a non-learned baseline, or a trained checkpoint that knows its model, its
//! config and the dataset and scene it was trained on (`run.json`).

use std::path::{Path, PathBuf};

use super::PipelineError;
use super::evaluate::EvalSettings;
use crate::data::{WindowPrediction, WindowSet};
use crate::eval::SampledScores;
use crate::model::ensemble::combine;
use crate::model::predict::{PredictConfig, Predictions, nll, predict};
use crate::model::{Forecaster, ModelName, backend, predict_baseline};
use crate::train::{Preset, RunInfo, open_run};
use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::Tensor;
use sha2::{Digest, Sha256};

/// A trained model ready to predict.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    /// The run directory (`bench train --out`).
    pub dir: PathBuf,
    pub info: RunInfo,
    pub model: Forecaster,
    /// SHA-256 of the loaded weights' values, parameter by parameter in module order (the
    /// `best` checkpoint, else `last`). Unlike the `.bpk` file's bytes, which also hold the
    /// parameter ids (random in checkpoints written before ids came from the seed), it depends on
    /// the values alone.
    pub weights_sha256: String,
}

/// Hashes every float parameter's shape and values in module order, and counts the values that
/// are not finite.
struct WeightsHasher {
    hash: Sha256,
    non_finite: usize,
    values: usize,
}

impl ModuleVisitor for WeightsHasher {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let data = param.val().into_data();
        self.hash.update(format!("{:?}", data.shape()).as_bytes());
        self.hash.update(data.as_bytes());
        if let Ok(v) = data.try_to_vec::<f32>() {
            self.values += v.len();
            self.non_finite += v.iter().filter(|x| !x.is_finite()).count();
        }
    }
}

/// SHA-256 of a model's weights (see [`Checkpoint::weights_sha256`]) and how many of them are
/// not finite.
pub fn weights_digest(model: &Forecaster) -> (String, usize, usize) {
    let mut h = WeightsHasher {
        hash: Sha256::new(),
        non_finite: 0,
        values: 0,
    };
    model.visit(&mut h);
    let digest = h
        .hash
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    (digest, h.non_finite, h.values)
}

impl Checkpoint {
    /// Opens a run directory's best checkpoint (else its last), refusing non-finite weights.
    pub fn open(dir: &Path) -> Result<Checkpoint, PipelineError> {
        let device = backend::device();
        let (info, model) = open_run(dir, &device).map_err(|e| {
            PipelineError::from(e).during(format!("opening checkpoint {}", dir.display()))
        })?;
        let (weights_sha256, non_finite, values) = weights_digest(&model);
        if non_finite > 0 {
            // A model with NaN or infinite weights predicts NaN: refuse it rather than score it.
            return Err(PipelineError::Usage(format!(
                "checkpoint {}: {non_finite} of its {values} weights are not finite (NaN or infinite); expected a checkpoint of a run that trained without diverging",
                dir.display()
            )));
        }
        Ok(Checkpoint {
            dir: dir.to_path_buf(),
            info,
            model,
            weights_sha256,
        })
    }
}

/// Which run a score came from, as `table.json` and `bench eval --json` record it: enough to
/// find the run again and to tell whether its weights are the ones scored.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CheckpointRef {
    /// The run directory, as given (`bench eval --checkpoint`, or the table's run directory).
    pub dir: String,
    /// The training seed (`config.seed` of its `run.json`).
    pub seed: u64,
    /// SHA-256 of the scored weights' values ([`Checkpoint::weights_sha256`]).
    pub weights_sha256: String,
    /// The datasets added to its training data (`bench train --augment`; absent when none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub augment: Vec<String>,
}

/// A baseline, a checkpoint, or a seed ensemble of checkpoints ([`crate::model::ensemble`]).
#[derive(Debug, Clone)]
pub enum Predictor {
    Baseline(ModelName),
    Learned(Box<Checkpoint>),
    /// Two or more checkpoints of one model, config, dataset and scene, trained at different
    /// seeds (checked by [`Predictor::open_ensemble`]).
    Ensemble(Vec<Checkpoint>),
}

impl Predictor {
    /// A non-learned baseline; a learned model name is refused (it needs a checkpoint).
    pub fn baseline(model: ModelName) -> Result<Predictor, PipelineError> {
        if model.is_learned() {
            return Err(crate::model::ModelError::Learned(model.name()).into());
        }
        Ok(Predictor::Baseline(model))
    }

    /// Opens a run directory: its `run.json` says which model it is.
    pub fn open(dir: &Path) -> Result<Predictor, PipelineError> {
        Ok(Predictor::Learned(Box::new(Checkpoint::open(dir)?)))
    }

    /// Opens the run directories of a seed ensemble (one directory: that checkpoint alone).
    /// Every member must be a run of the same model, preset, dataset, scene, training data and
    /// config but for the seeds, and no two may share a seed.
    pub fn open_ensemble(dirs: &[PathBuf]) -> Result<Predictor, PipelineError> {
        if let [dir] = dirs {
            return Predictor::open(dir);
        }
        let members = dirs
            .iter()
            .map(|d| Checkpoint::open(d))
            .collect::<Result<Vec<_>, _>>()?;
        super::members::check_members(&members)?;
        Ok(Predictor::Ensemble(members))
    }

    /// The runs it scores, in member order (empty for a baseline).
    pub fn checkpoint_refs(&self) -> Vec<CheckpointRef> {
        let members: &[Checkpoint] = match self {
            Predictor::Baseline(_) => &[],
            Predictor::Learned(c) => std::slice::from_ref(c.as_ref()),
            Predictor::Ensemble(m) => m,
        };
        members
            .iter()
            .map(|c| CheckpointRef {
                dir: c.dir.display().to_string(),
                seed: c.info.config.seed,
                weights_sha256: c.weights_sha256.clone(),
                augment: c.info.augment.clone(),
            })
            .collect()
    }

    /// The first checkpoint (the only one of a learned predictor).
    fn checkpoint(&self) -> Option<&Checkpoint> {
        match self {
            Predictor::Baseline(_) => None,
            Predictor::Learned(c) => Some(c),
            Predictor::Ensemble(m) => m.first(),
        }
    }

    pub fn model(&self) -> ModelName {
        match self {
            Predictor::Baseline(m) => *m,
            _ => self.checkpoint().map(|c| c.info.config.model).unwrap(),
        }
    }

    /// The name of the rows it scores: the model's, with `_xK` for an ensemble of K.
    pub fn label(&self) -> String {
        match self {
            Predictor::Ensemble(m) => format!("{}_x{}", self.model().name(), m.len()),
            _ => self.model().name().to_string(),
        }
    }

    /// The training preset of a checkpoint.
    pub fn preset(&self) -> Option<Preset> {
        self.checkpoint().map(|c| c.info.config.preset)
    }

    /// The SHA-256 of a checkpoint's weights (empty for a baseline; an ensemble's members' joined
    /// by `+`).
    pub fn weights_sha256(&self) -> String {
        match self {
            Predictor::Baseline(_) => String::new(),
            Predictor::Learned(c) => c.weights_sha256.clone(),
            Predictor::Ensemble(m) => m
                .iter()
                .map(|c| c.weights_sha256.as_str())
                .collect::<Vec<_>>()
                .join("+"),
        }
    }

    /// The (dataset, scene) a checkpoint was trained for.
    pub fn trained_on(&self) -> Option<(&str, &str)> {
        self.checkpoint()
            .map(|c| (c.info.dataset.as_str(), c.info.scene.as_str()))
    }

    /// What identifies the predictions: the baseline's name, or the checkpoint's weights,
    /// config and data digest (an ensemble: its members' in order).
    pub fn digest(&self) -> String {
        let of = |c: &Checkpoint| {
            format!(
                "{} {} {} {}",
                c.info.config.model.name(),
                c.weights_sha256,
                c.info.data_digest,
                serde_json::to_string(&c.info.config).unwrap_or_default()
            )
        };
        match self {
            Predictor::Baseline(m) => m.name().to_string(),
            Predictor::Learned(c) => of(c),
            Predictor::Ensemble(m) => format!(
                "ensemble of {}: {}",
                m.len(),
                m.iter().map(of).collect::<Vec<_>>().join(" + ")
            ),
        }
    }

    /// Refuses to score a checkpoint on data it was trained on: another scene of the dataset it
    /// was trained on (a leave-one-out run trained on every other scene's train part).
    pub fn check_unseen(&self, set: &WindowSet) -> Result<(), PipelineError> {
        match self.trained_on() {
            Some((dataset, scene)) if dataset == set.dataset && scene != set.scene => {
                Err(PipelineError::Usage(format!(
                    "the checkpoint was trained on the `{scene}` split of {dataset}, whose train part holds the other scenes of {dataset}; scoring it on `{}` would test it on data it was trained on. Expected --scene {scene}, or another dataset",
                    set.scene
                )))
            }
            _ => Ok(()),
        }
    }

    /// Predicts every window of `set`: point predictions (and samples for a learned model),
    /// plus the learned model's sampled-rollout figures and NLL.
    pub fn predict(
        &self,
        set: &WindowSet,
        settings: &EvalSettings,
        threads: usize,
    ) -> Result<(Vec<WindowPrediction>, SampledScores), PipelineError> {
        match self {
            Predictor::Baseline(m) => Ok((
                predict_baseline(*m, &set.recordings, &set.windows, &set.protocol)?,
                SampledScores::default(),
            )),
            Predictor::Learned(c) => {
                let pc = predict_config(settings, threads);
                let p = predict_checkpoint(c, set, &pc)?;
                let (recs, windows, protocol) = (&set.recordings, &set.windows, &set.protocol);
                let fc = &c.info.config.forecaster;
                let nll = nll(
                    &c.model,
                    fc,
                    recs,
                    windows,
                    protocol,
                    &pc,
                    &backend::device(),
                )?;
                let scores = sampled_scores(&p, nll);
                Ok((p.windows, scores))
            }
            Predictor::Ensemble(members) => {
                // Each member keeps all its samples: the mixture takes sample k from member
                // k mod K, so every member must be drawn from at least once.
                let most = max_members(settings);
                if members.len() > most {
                    return Err(PipelineError::Usage(format!(
                        "an ensemble of {} checkpoints, but the evaluation draws {} samples per agent and scores best-of-{}: members past the {most}th would give none of them; expected at most {most} members",
                        members.len(),
                        settings.samples,
                        settings.best_of
                    )));
                }
                let pc = PredictConfig {
                    best_of: settings.samples,
                    ..predict_config(settings, threads)
                };
                let each = members
                    .iter()
                    .map(|c| predict_checkpoint(c, set, &pc))
                    .collect::<Result<Vec<_>, _>>()?;
                let p = combine(&each, &set.windows, &set.protocol, settings.best_of)?;
                let scores = sampled_scores(&p, None);
                Ok((p.windows, scores))
            }
        }
    }
}

/// The most members a seed ensemble may have under `settings`: each must give at least one of
/// the best-of-K samples (any number when nothing is sampled).
pub fn max_members(settings: &EvalSettings) -> usize {
    match settings.samples.min(settings.best_of) {
        0 => usize::MAX,
        n => n,
    }
}

fn predict_config(settings: &EvalSettings, threads: usize) -> PredictConfig {
    PredictConfig {
        samples: settings.samples,
        sampling: settings.sampling,
        best_of: settings.best_of,
        seed: settings.seed,
        threads,
        ..PredictConfig::default()
    }
}

/// One checkpoint's rollouts of every window of `set`.
fn predict_checkpoint(
    c: &Checkpoint,
    set: &WindowSet,
    pc: &PredictConfig,
) -> Result<Predictions, PipelineError> {
    let fc = &c.info.config.forecaster;
    let (recs, windows, protocol) = (&set.recordings, &set.windows, &set.protocol);
    Ok(predict(
        &c.model,
        fc,
        recs,
        windows,
        protocol,
        pc,
        &backend::device(),
    )?)
}

fn sampled_scores(p: &Predictions, nll_nats: Option<f64>) -> SampledScores {
    SampledScores {
        paper_ade_m: p.paper_ade_m,
        paper_fde_m: p.paper_fde_m,
        paper_samples: (p.samples > 0).then_some(p.samples),
        nll_nats,
    }
}
