//! Training settings and the three presets.

use serde::{Deserialize, Serialize};

use crate::model::{ForecasterConfig, ModelError, ModelName};

/// A named set of training settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The paper's sizes: LSTM 256, embeddings 64, batch 24, 100 epochs (a GPU or a long run).
    Paper,
    /// Sized for the five-scene table for `hh` and `hho` on 2 CPU cores (see the README figures):
    /// small models, 4 epochs × 1200 windows, scheduled sampling, the learning rate decaying to
    /// a tenth, 2 shards; its sampled rollouts are drawn around the mean rollout.
    Default,
    /// `default` trained twice as long (8 epochs, the rate's cosine over all 8): the hh + hho
    /// five-scene table in under an hour on 2 cores (README, "Longer training"); `bench run`
    /// keeps `default`, a 10-minute run.
    Long,
    /// A minute or two: tests and CI.
    Quick,
}

impl Preset {
    pub fn name(self) -> &'static str {
        match self {
            Preset::Paper => "paper",
            Preset::Default => "default",
            Preset::Long => "long",
            Preset::Quick => "quick",
        }
    }
}

/// Default human-obstacle threshold λ in metres.
///
/// The paper's λ = 0.5 is in normalised image units (pixel coordinates scaled to [0, 1]). With
/// our world frames one normalised unit spans the camera's ground extent: about 7.6 m (hotel,
/// short side) to 15.5 m (UCY) and 22 m (ETH), so the literal conversion gives 3.8–11 m, i.e. in
/// the UCY and ETH scenes nearly every obstacle would be connected to nearly every pedestrian. We
/// take 4 m, the lower end of the literal range (hotel), which keeps the edge meaning "an
/// obstacle near enough to matter" as the paper intends. Chosen from the geometry alone, not
/// tuned on any split.
pub const DEFAULT_LAMBDA_M: f64 = 4.0;

/// Everything a training run depends on besides the data (saved beside the checkpoints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    pub preset: Preset,
    pub model: ModelName,
    pub forecaster: ForecasterConfig,
    pub epochs: usize,
    /// Windows per batch.
    pub batch_size: usize,
    /// Padded agent pairs `B·N²` per batch (bounds the memory of the spatial edges).
    pub max_pairs: usize,
    /// Adam learning rate.
    pub lr: f64,
    /// Adam ε (PyTorch's 1e-8, not burn's default 1e-5).
    pub adam_epsilon: f32,
    /// Gradient clipping by the global norm over all parameters (as the paper's code did).
    pub clip_global_norm: f64,
    /// Early stopping: epochs without a better validation ADE.
    pub patience: usize,
    /// Train on this many windows per epoch (`None`: all): a random subset of a larger set, a
    /// smaller one passed over again (reshuffled) until the epoch is full.
    pub train_windows_per_epoch: Option<usize>,
    /// Validate on this many evenly spaced validation windows (`None`: all).
    pub val_windows: Option<usize>,
    /// Random rotation of every training window (augmentation).
    pub rotate: bool,
    /// Scheduled sampling: the probability that a training window's 12 predicted steps are fed
    /// the model's own mean prediction (as in the deterministic rollout) instead of the ground
    /// truth, each target then being the true next position minus the fed one. 0: pure teacher
    /// forcing (the usual S-RNN practice; runs written before this field existed).
    #[serde(default)]
    pub feed_predicted: f64,
    /// Annealed feeding: the share fed the model's own prediction grows linearly from 0 in the
    /// first epoch to `feed_predicted` at this epoch (0-based) and stays there
    /// ([`TrainConfig::feed_probability`]), so a small split learns from the truth first.
    /// 0: `feed_predicted` from the first epoch (runs written before this field existed; not
    /// written when 0, so their config JSON and `config_sha256` are unchanged).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub feed_anneal_epochs: usize,
    /// Cosine decay of the learning rate over the run: from `lr` at the first batch to this
    /// share of it after the last epoch's last batch ([`TrainConfig::lr_at`]), so the last
    /// epochs take smaller steps. `None`: the constant `lr` (runs written before this field
    /// existed; not written then, so their config JSON and `config_sha256` are unchanged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lr_decay_to: Option<f64>,
    /// Data-parallel shards per batch: each batch's windows are split into this many parts
    /// whose gradients are computed on separate model replicas (side by side when threads
    /// allow) and averaged, weighted by agents (`train::shards`). The same step as one pass, up
    /// to rounding; the weights depend on this count, never on the threads. 1: one pass (runs
    /// written before this field existed). Not written when 1, so the config JSON, and with it
    /// the `config_sha256` of every checkpoint trained before the field existed, is unchanged.
    #[serde(default = "one_shard", skip_serializing_if = "is_one_shard")]
    pub shards: usize,
    /// Weight w of the displacement error in the training loss: NLL + w · the mean Euclidean
    /// distance between each step's predicted mean and its target ([`displacement_error`]).
    /// Under scheduled sampling at P = 1 each target is the true next position minus the
    /// model's own mean position, so that distance is the deterministic rollout's error at the
    /// step, the per-step term of the ADE the evaluation scores, weighted equally over the
    /// steps (the NLL divides each step's error by its predicted σ², so late, uncertain steps
    /// count less). 0: the NLL alone (runs written before this field existed; not written when
    /// 0, so their config JSON and `config_sha256` are unchanged).
    ///
    /// [`displacement_error`]: crate::model::forecaster::displacement_error
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    pub displacement_loss: f64,
    /// Weight of the obstacle term in the training loss: + w · the mean depth (m) of the
    /// predicted positions inside the body-radius margin (0.2 m, the collision metric's) of an
    /// obstacle, at the steps whose true position is clear of it ([`obstacle_penetration`],
    /// `train::obstacle_loss`). 0: no term (runs written before this field existed; not
    /// written when 0, so their config JSON and `config_sha256` are unchanged).
    ///
    /// [`obstacle_penetration`]: crate::model::forecaster::obstacle_penetration
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    pub obstacle_loss: f64,
    /// Weight averaging: the decay d of an exponential moving average of the weights, updated
    /// after every optimizer step (average ← d · average + (1 − d) · weights; `train::average`).
    /// The average is what is validated each epoch and kept as `best`; `last` keeps both. `None`:
    /// the weights themselves (runs written before this field existed; not written then, so
    /// their config JSON and `config_sha256` are unchanged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight_average: Option<f64>,
    /// Seed of the shuffling, rotations and weight initialisation.
    pub seed: u64,
}

fn is_zero(k: &usize) -> bool {
    *k == 0
}

fn is_zero_f64(w: &f64) -> bool {
    *w == 0.0
}

fn one_shard() -> usize {
    1
}

fn is_one_shard(k: &usize) -> bool {
    *k == 1
}

impl TrainConfig {
    /// Trains at `seed`: the weight initialisation and parameter ids (`forecaster.seed`) and the
    /// shuffling, rotations and feeding draws (`seed`) together, as `bench train --seed` and the
    /// members of a seed ensemble do.
    pub fn set_seed(&mut self, seed: u64) {
        self.seed = seed;
        self.forecaster.seed = seed;
    }

    /// The share of training windows fed the model's own prediction in `epoch` (0-based):
    /// `feed_predicted`, or with `feed_anneal_epochs` K its share `epoch / K` up to K.
    pub fn feed_probability(&self, epoch: usize) -> f64 {
        let p = self.feed_predicted.clamp(0.0, 1.0);
        match self.feed_anneal_epochs {
            0 => p,
            k => p * (epoch.min(k) as f64 / k as f64),
        }
    }

    /// The learning rate of batch `batch` of `batches` in `epoch` (0-based): `lr`, or with
    /// `lr_decay_to` f the cosine from `lr` to f·`lr` over the run's `epochs`.
    pub fn lr_at(&self, epoch: usize, batch: usize, batches: usize) -> f64 {
        let Some(f) = self.lr_decay_to else {
            return self.lr;
        };
        let t = (epoch as f64 + batch as f64 / batches.max(1) as f64) / self.epochs.max(1) as f64;
        let cos = (1.0 + (std::f64::consts::PI * t.clamp(0.0, 1.0)).cos()) / 2.0;
        self.lr * (f + (1.0 - f) * cos)
    }

    /// The preset's settings for a learned model.
    pub fn preset(preset: Preset, model: ModelName) -> Result<TrainConfig, ModelError> {
        let (aggregator, obstacles) = model.graph().ok_or(ModelError::NotLearned(model.name()))?;
        let cv_origin = model.head() == crate::model::Head::CvOrigin;
        let fc = |edge: usize, node: usize, embed: usize| ForecasterConfig {
            aggregator,
            obstacles,
            lambda_m: DEFAULT_LAMBDA_M,
            edge_hidden: edge,
            node_hidden: node,
            embed,
            attention: embed,
            prelu_alpha: 0.2,
            seed: 42,
            head: model.head(),
            normalise_inputs: false,
        };
        let base = |forecaster: ForecasterConfig| TrainConfig {
            preset,
            model,
            forecaster,
            epochs: 100,
            batch_size: 24,
            max_pairs: 1 << 20,
            lr: 1e-3,
            adam_epsilon: 1e-8,
            clip_global_norm: 10.0,
            patience: 100,
            train_windows_per_epoch: None,
            val_windows: None,
            rotate: true,
            feed_predicted: 0.0,
            feed_anneal_epochs: 0,
            lr_decay_to: None,
            shards: 1,
            displacement_loss: 0.0,
            obstacle_loss: 0.0,
            weight_average: None,
            seed: 42,
        };
        Ok(match preset {
            Preset::Paper => base(fc(256, 256, 64)),
            // Small batches: on 2 cores the number of Adam steps, not the batch, limits what an
            // hour buys (one epoch of 1000 windows at batch 4 reached a validation ADE of 0.78 m
            // on the hotel split, at batch 16 1.60 m, at the same windows/s).
            // Scheduled sampling at P = 1 (train what the deterministic rollout scores): lower
            // best validation ADE than teacher forcing on 7 of the 10 val parts of the five
            // leave-one-out splits, and no early stop (README, "Scheduled sampling"). Two
            // shards: `bench train` uses both cores (1.66× on the hotel split), the weights do
            // not depend on the threads, and the CV-origin evidence on all five val parts was
            // measured with them. The learning rate decays by a cosine to a tenth over the run:
            // lower best validation ADE for hho on all five val parts (mean 0.526 against
            // 0.547 m) and for hho_cv on four (0.461 against 0.473 m; README, "Learning-rate
            // decay").
            //
            // The CV-origin heads add the displacement error to the loss (weight 4) and run all
            // 4 epochs (patience 4): lower best validation ADE for hho_cv on the five val parts
            // (README, "Displacement error in the loss"). The plain head keeps the NLL alone
            // (no gain at weights 1 and 4) and patience 2, so its runs are unchanged.
            //
            // hho_cv adds the obstacle term (weight 160): on the five val parts fewer obstacle
            // collisions than without it and than hh_cv on every one, at a mean validation ADE
            // 0.001 m higher (README, "Obstacles in the loss"). The models without obstacle
            // edges, and the plain H-H-O, keep none.
            Preset::Default => TrainConfig {
                epochs: 4,
                batch_size: 4,
                max_pairs: 16_384,
                patience: if cv_origin { 4 } else { 2 },
                displacement_loss: if cv_origin { 4.0 } else { 0.0 },
                obstacle_loss: if model == ModelName::HhoCv {
                    160.0
                } else {
                    0.0
                },
                train_windows_per_epoch: Some(1200),
                val_windows: Some(200),
                feed_predicted: 1.0,
                lr_decay_to: Some(0.1),
                shards: 2,
                ..base(fc(32, 64, 16))
            },
            // Longer training: lower best validation ADE than `default` for hho on all five val
            // parts (README, "Longer training").
            Preset::Long => TrainConfig {
                preset,
                epochs: 8,
                ..Self::preset(Preset::Default, model)?
            },
            Preset::Quick => TrainConfig {
                epochs: 2,
                batch_size: 8,
                max_pairs: 4096,
                patience: 2,
                train_windows_per_epoch: Some(96),
                val_windows: Some(48),
                ..base(fc(8, 16, 8))
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::{Preset, TrainConfig};
    use crate::model::ModelName;

    #[test]
    fn long_is_default_trained_for_eight_epochs() {
        for model in [
            ModelName::Hh,
            ModelName::Hho,
            ModelName::Srnn,
            ModelName::HhoCv,
        ] {
            let d = TrainConfig::preset(Preset::Default, model).expect("learned");
            let l = TrainConfig::preset(Preset::Long, model).expect("learned");
            assert_eq!((l.epochs, l.preset), (8, Preset::Long));
            let same = TrainConfig {
                epochs: d.epochs,
                preset: Preset::Default,
                ..l.clone()
            };
            assert_eq!(same, d, "{model:?}");
        }
        let v = serde_json::to_value(TrainConfig::preset(Preset::Long, ModelName::Hho).unwrap());
        assert_eq!(v.unwrap()["preset"], "long");
    }

    #[test]
    fn only_the_cv_origin_heads_add_the_displacement_error_at_default() {
        for (model, weight, patience) in [
            (ModelName::Hho, 0.0, 2),
            (ModelName::Hh, 0.0, 2),
            (ModelName::Srnn, 0.0, 2),
            (ModelName::HhoCv, 4.0, 4),
            (ModelName::HhCv, 4.0, 4),
        ] {
            for preset in [Preset::Default, Preset::Long] {
                let c = TrainConfig::preset(preset, model).unwrap();
                assert_eq!(
                    (c.displacement_loss, c.patience),
                    (weight, patience),
                    "{model:?}"
                );
            }
            let q = TrainConfig::preset(Preset::Quick, model).unwrap();
            assert_eq!(q.displacement_loss, 0.0);
        }
    }

    #[test]
    fn one_shard_is_not_written_so_older_run_digests_still_match() {
        let mut cfg = TrainConfig::preset(Preset::Quick, ModelName::Hho).expect("learned");
        let one = serde_json::to_value(&cfg).unwrap();
        assert!(one.get("shards").is_none(), "{one}");
        let back: TrainConfig = serde_json::from_value(one).unwrap();
        assert_eq!(back, cfg);
        cfg.shards = 2;
        let two = serde_json::to_value(&cfg).unwrap();
        assert_eq!(two["shards"], 2);
        assert_eq!(serde_json::from_value::<TrainConfig>(two).unwrap(), cfg);
    }

    #[test]
    fn the_learning_rate_decays_by_a_cosine_and_is_not_written_when_constant() {
        let quick = TrainConfig::preset(Preset::Quick, ModelName::Hho).unwrap();
        assert!(
            !serde_json::to_string(&quick)
                .unwrap()
                .contains("lr_decay_to")
        );
        assert_eq!(quick.lr_at(1, 99, 100), quick.lr);
        let cfg = TrainConfig::preset(Preset::Default, ModelName::Hho).unwrap();
        assert_eq!(cfg.lr_decay_to, Some(0.1));
        assert_eq!(cfg.lr_at(0, 0, 100), 1e-3);
        // Half way through the run: the mean of the two ends.
        assert!((cfg.lr_at(2, 0, 100) - 0.55e-3).abs() < 1e-12);
        // The last batch is just above the floor, which the end of the run reaches.
        let last = cfg.lr_at(3, 99, 100);
        assert!(last > 1e-4 && last < 1.001e-4, "{last}");
        assert!((cfg.lr_at(4, 0, 100) - 1e-4).abs() < 1e-15);
        // Falling at every batch.
        let lrs: Vec<f64> = (0..4)
            .flat_map(|e| (0..10).map(move |b| (e, b)))
            .map(|(e, b)| cfg.lr_at(e, b, 10))
            .collect();
        assert!(lrs.windows(2).all(|w| w[1] < w[0]));
        let v = serde_json::to_value(&cfg).unwrap();
        assert_eq!(v["lr_decay_to"], 0.1);
        assert_eq!(serde_json::from_value::<TrainConfig>(v).unwrap(), cfg);
    }

    #[test]
    fn annealed_feeding_grows_to_the_set_share_and_is_not_written_when_off() {
        let mut cfg = TrainConfig::preset(Preset::Default, ModelName::Hho).unwrap();
        assert!(
            !serde_json::to_string(&cfg)
                .unwrap()
                .contains("feed_anneal_epochs")
        );
        assert_eq!(
            (0..4).map(|e| cfg.feed_probability(e)).collect::<Vec<_>>(),
            [1.0; 4]
        );
        cfg.feed_anneal_epochs = 2;
        assert_eq!(
            (0..4).map(|e| cfg.feed_probability(e)).collect::<Vec<_>>(),
            [0.0, 0.5, 1.0, 1.0]
        );
        cfg.feed_predicted = 0.5;
        assert_eq!(cfg.feed_probability(1), 0.25);
        let v = serde_json::to_value(&cfg).unwrap();
        assert_eq!(v["feed_anneal_epochs"], 2);
        assert_eq!(serde_json::from_value::<TrainConfig>(v).unwrap(), cfg);
    }
}
