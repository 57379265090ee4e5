//! A learned model's training run, as a cache entry: found and reused when its config and
//! training data match, resumed when a killed run left it unfinished, trained when missing.
//!
//! Run directories: `<runs>/<dataset>/<scene>/<model>_<preset>` (what `bench train` and
//! `bench table` write, so their runs are reused). When that directory holds a run of another
//! config or other data (a `bench train --epochs 10`, or a dataset re-simulated from a changed
//! scenario, or a run of an older training revision, [`crate::train::REVISION`]), the run goes
//! to `<model>_<preset>-<key>` beside it, `key` the first 12 hex digits of the SHA-256 of the
//! config, the data digest and the training revision: nothing that is there is overwritten.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::augment::{augmentation, augmented_dir};
use super::progress::Progress;
use super::{During, PipelineError};
use crate::data::{Dataset, Part, Recording};
use crate::model::ModelName;
use crate::train::checkpoint::{data_digest, read_json, resolve};
use crate::train::{Preset, RunInfo, TrainConfig, TrainOptions, TrainState, train};

/// The data a run trains on.
#[derive(Debug, Clone)]
pub enum TrainData {
    /// A scene's leave-one-out split of a dataset (its train and val parts, loaded when planned).
    Split(Dataset),
    /// Recordings gathered by the caller under a name of its own (a stress family: the train and
    /// val parts of every level together).
    Recordings {
        name: String,
        train: Vec<Recording>,
        val: Vec<Recording>,
    },
}

/// What to train: a model at a preset on one scene's leave-one-out split (or on gathered
/// recordings).
#[derive(Debug, Clone)]
pub struct TrainJob {
    pub data: TrainData,
    pub scene: String,
    pub model: ModelName,
    pub preset: Preset,
    /// The runs root (`runs`).
    pub runs: PathBuf,
    /// Retrain even when a finished run with the same config and data exists (it is replaced).
    pub fresh: bool,
    /// Train at this seed instead of the preset's (a member of a seed ensemble): the run lives
    /// in `<model>_<preset>_seed<S>` beside the canonical directory. `None` or the preset's own
    /// seed: the canonical run.
    pub seed: Option<u64>,
    /// Datasets whose train parts are added to a split's training recordings (`bench table
    /// --augment`, checked as `bench train --augment` checks them,
    /// [`super::augment::augmentation`]); the run lives in `<model>_<preset>_with_<names>`.
    pub augment: Vec<AugmentSource>,
    /// Another training set's mean agents per window: the epoch's windows are raised so that
    /// this run trains on at least as many agents per epoch as that one ([`super::budget`];
    /// `bench run`'s synthetic side, matched to its real side). `None`: the preset's windows.
    pub match_agents: Option<f64>,
}

/// A dataset added to the training data: how it was given and its card's name (which names
/// the run's directory).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AugmentSource {
    pub spec: String,
    pub name: String,
}

/// How a run came to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// A finished run with the same config and data was found.
    Reused,
    /// An unfinished run with the same config and data was continued.
    Resumed,
    /// Trained from scratch.
    Trained,
}

impl RunStatus {
    pub fn name(self) -> &'static str {
        match self {
            RunStatus::Reused => "reused",
            RunStatus::Resumed => "resumed",
            RunStatus::Trained => "trained",
        }
    }
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct TrainedRun {
    pub dir: PathBuf,
    pub status: RunStatus,
    pub info: RunInfo,
    pub state: TrainState,
    /// Seconds spent training in this command (`None` when reused).
    pub train_s: Option<f64>,
    pub windows_per_s: Option<f64>,
}

/// The canonical run directory of a (dataset, scene, model, preset) under `root`.
pub fn run_dir(
    root: &Path,
    dataset: &str,
    scene: &str,
    model: ModelName,
    preset: Preset,
) -> PathBuf {
    root.join(dataset)
        .join(scene)
        .join(format!("{}_{}", model.name(), preset.name()))
}

/// The directory of the seed-`seed` member of the ensemble whose canonical run is `canonical`:
/// `<model>_<preset>_seed<S>` beside it (the `_seed<S>` naming of a crowd's draws).
pub fn member_dir(canonical: &Path, seed: u64) -> PathBuf {
    super::draws::draw_dir(canonical, seed)
}

/// Whether `dir` holds a run of exactly this config and data.
fn matches(dir: &Path, cfg: &TrainConfig, digest: &str) -> Option<bool> {
    let info: RunInfo = read_json(&dir.join("run.json")).ok()?;
    Some(
        info.config == *cfg
            && info.data_digest == digest
            && info.training_revision == crate::train::REVISION,
    )
}

/// Where the run of `cfg` on data `digest` lives (see the module doc).
pub fn locate(canonical: &Path, cfg: &TrainConfig, digest: &str) -> PathBuf {
    if !canonical.join("run.json").is_file() || matches(canonical, cfg, digest) == Some(true) {
        return canonical.to_path_buf();
    }
    let mut h = Sha256::new();
    h.update(serde_json::to_string(cfg).unwrap_or_default().as_bytes());
    h.update(digest.as_bytes());
    // With the revision in the key, a run of an older revision is never found under it.
    h.update(format!("training revision {}", crate::train::REVISION).as_bytes());
    let key: String = h
        .finalize()
        .iter()
        .take(6)
        .map(|b| format!("{b:02x}"))
        .collect();
    let name = canonical
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    canonical.with_file_name(format!("{name}-{key}"))
}

/// The state of a finished run in `dir`, if it holds one.
pub fn finished_run(dir: &Path) -> Option<TrainState> {
    finished_state(dir)
}

fn finished_state(dir: &Path) -> Option<TrainState> {
    resolve(dir, "last")
        .and_then(|d| read_json::<TrainState>(&d.join("state.json")).ok())
        .filter(|s| s.finished.is_some())
}

impl TrainJob {
    /// The name runs are filed under (`runs/<dataset>/<scene>/…`, `run.json`'s `dataset`).
    pub fn dataset_name(&self) -> &str {
        match &self.data {
            TrainData::Split(ds) => &ds.card.name,
            TrainData::Recordings { name, .. } => name,
        }
    }

    /// `model on dataset/scene`, for messages.
    pub fn label(&self) -> String {
        format!(
            "{} on {}/{}{}",
            self.model.name(),
            self.dataset_name(),
            self.scene,
            self.member_seed()
                .map(|s| format!(" (seed {s})"))
                .unwrap_or_default()
        )
    }

    /// The train and val recordings, the augmentation's train parts added to the train ones.
    pub fn training_data(&self) -> Result<(Vec<Recording>, Vec<Recording>), PipelineError> {
        let what = || format!("training {}", self.label());
        match &self.data {
            TrainData::Split(ds) => {
                let mut train = ds.load(&self.scene, Part::Train).during(what)?;
                let val = ds.load(&self.scene, Part::Val).during(what)?;
                if !self.augment.is_empty() {
                    let specs: Vec<String> = self.augment.iter().map(|a| a.spec.clone()).collect();
                    let aug = augmentation(ds, &self.scene, &[&train, &val], &specs)?;
                    train.extend(aug.train);
                }
                Ok((train, val))
            }
            TrainData::Recordings { .. } if !self.augment.is_empty() => {
                Err(PipelineError::Usage(format!(
                    "training {}: --augment adds to a dataset's split only",
                    self.label()
                )))
            }
            TrainData::Recordings { train, val, .. } => Ok((train.clone(), val.clone())),
        }
    }

    /// The card names of the added datasets (`run.json`'s `augment`).
    fn augment_names(&self) -> Vec<String> {
        self.augment.iter().map(|a| a.name.clone()).collect()
    }

    /// The preset's config for this model (at [`TrainJob::seed`] when given).
    pub fn config(&self) -> Result<TrainConfig, PipelineError> {
        let mut cfg = TrainConfig::preset(self.preset, self.model)?;
        if let Some(seed) = self.seed {
            cfg.set_seed(seed);
        }
        Ok(cfg)
    }

    /// The run's directory before [`locate`] looks for a matching config in it: the canonical
    /// one, or an ensemble member's beside it.
    pub fn home(&self) -> PathBuf {
        let canonical = augmented_dir(
            run_dir(
                &self.runs,
                self.dataset_name(),
                &self.scene,
                self.model,
                self.preset,
            ),
            &self.augment_names(),
        );
        match self.member_seed() {
            Some(seed) => member_dir(&canonical, seed),
            None => canonical,
        }
    }

    /// The seed of an ensemble member other than the preset's own, which names its directory.
    fn member_seed(&self) -> Option<u64> {
        let preset_seed = TrainConfig::preset(self.preset, self.model).map(|c| c.seed);
        self.seed.filter(|&s| preset_seed.map_or(true, |p| p != s))
    }

    /// Finds where the run lives and whether it is finished (loads the training data, whose
    /// digest is part of the run's identity). Nothing is written.
    pub fn plan(&self) -> Result<Plan, PipelineError> {
        let (train_recs, val_recs) = self.training_data()?;
        let cfg = match self.match_agents {
            Some(target) => super::budget::match_agents(
                self.config()?,
                super::budget::agents_per_window(&train_recs),
                Some(target),
            ),
            None => self.config()?,
        };
        let digest = data_digest(&train_recs, &val_recs);
        let dir = locate(&self.home(), &cfg, &digest);
        let finished = if self.fresh {
            None
        } else {
            finished_state(&dir)
        };
        Ok(Plan {
            dir,
            cfg,
            train_recs,
            val_recs,
            finished,
        })
    }

    /// Trains the run if it is missing (or resumes it), else reuses it.
    pub fn ensure(&self, progress: &Progress) -> Result<TrainedRun, PipelineError> {
        let plan = self.plan()?;
        self.run_plan(plan, progress)
    }

    /// Carries out a [`plan`](TrainJob::plan).
    pub fn run_plan(&self, plan: Plan, progress: &Progress) -> Result<TrainedRun, PipelineError> {
        let what = || format!("training {}", self.label());
        let Plan {
            dir,
            cfg,
            train_recs,
            val_recs,
            finished,
        } = plan;
        if let Some(state) = finished {
            let info: RunInfo = read_json(&dir.join("run.json")).during(what)?;
            return Ok(TrainedRun {
                dir,
                status: RunStatus::Reused,
                info,
                state,
                train_s: None,
                windows_per_s: None,
            });
        }
        if self.fresh && dir.join("run.json").is_file() {
            // Only a run of this very config and data is replaced: training is deterministic,
            // so nothing is lost but the time.
            std::fs::remove_dir_all(&dir).map_err(|e| PipelineError::io(&dir, &e))?;
        }
        let resume = dir.join("run.json").is_file();
        let opts = TrainOptions {
            resume,
            stop_after_epochs: None,
            progress: progress.has_bars(),
            bars: progress.multi().cloned(),
            dataset: self.dataset_name().to_string(),
            scene: self.scene.clone(),
            // Pipelines run their jobs side by side already.
            threads: 1,
            augment: self.augment_names(),
        };
        let t0 = Instant::now();
        let outcome = train(&cfg, &train_recs, &val_recs, &dir, &opts).during(what)?;
        let info: RunInfo = read_json(&dir.join("run.json")).during(what)?;
        Ok(TrainedRun {
            dir,
            status: if resume {
                RunStatus::Resumed
            } else {
                RunStatus::Trained
            },
            info,
            state: outcome.state,
            train_s: Some(t0.elapsed().as_secs_f64()),
            windows_per_s: outcome.windows_per_s,
        })
    }
}

/// Where a run lives, its config and data, and its state if it is finished.
#[derive(Debug, Clone)]
pub struct Plan {
    pub dir: PathBuf,
    pub cfg: TrainConfig,
    pub train_recs: Vec<Recording>,
    pub val_recs: Vec<Recording>,
    /// `Some` when a finished run of this config and data is there (and not `fresh`).
    pub finished: Option<TrainState>,
}

/// Carries out the `plans` of `jobs` (the same order), `workers` side by side, printing each
/// run's summary line as it ends. The first failure fails them all.
pub fn train_all(
    jobs: &[&TrainJob],
    plans: Vec<Plan>,
    workers: usize,
    progress: &Progress,
) -> Result<Vec<TrainedRun>, PipelineError> {
    // The queue's closure is shared by its threads: each takes its plan out once.
    let plans: Vec<std::sync::Mutex<Option<Plan>>> = plans
        .into_iter()
        .map(|p| std::sync::Mutex::new(Some(p)))
        .collect();
    let order: Vec<usize> = (0..jobs.len()).collect();
    let slots = crate::parallel::run_queue(
        jobs.len(),
        &order,
        vec![(); workers.min(jobs.len()).max(1)],
        |_, i| {
            let job = jobs[i];
            let plan = plans[i].lock().ok().and_then(|mut p| p.take());
            let run = match plan {
                Some(p) => job.run_plan(p, progress)?,
                None => job.ensure(progress)?,
            };
            progress.line(format!("  {}", summary_line(job, &run)));
            Ok::<_, PipelineError>(run)
        },
    );
    crate::parallel::into_results(slots, |i| {
        PipelineError::Usage(format!("training {} did not run", jobs[i].label()))
    })
}

/// `N trained, N resumed, N reused` of `runs`.
pub fn status_counts<'a>(runs: impl Iterator<Item = &'a TrainedRun> + Clone) -> String {
    let count = |s: RunStatus| runs.clone().filter(|r| r.status == s).count();
    format!(
        "{} trained, {} resumed, {} reused",
        count(RunStatus::Trained),
        count(RunStatus::Resumed),
        count(RunStatus::Reused)
    )
}

/// The one-line summary of a run, as `bench train` prints it.
pub fn summary_line(job: &TrainJob, run: &TrainedRun) -> String {
    let s = &run.state;
    let other_cpu = match run.status {
        RunStatus::Trained => None,
        RunStatus::Reused | RunStatus::Resumed => crate::machine::other_cpu_note(
            run.info.cpu.as_ref(),
            &crate::machine::Cpu::this_machine(),
        ),
    };
    format!(
        "{}: {} ({} epochs, {}; best epoch {} val ADE {}{}){}; run in {}{}",
        job.label(),
        run.status.name(),
        s.epochs_done,
        s.finished.as_deref().unwrap_or("not finished"),
        s.best_epoch
            .map(|e| e.to_string())
            .unwrap_or_else(|| "-".into()),
        s.best_val_ade_m
            .map(|v| format!("{v:.3} m"))
            .unwrap_or_else(|| "-".into()),
        run.windows_per_s
            .map(|v| format!(", {v:.1} windows/s"))
            .unwrap_or_default(),
        run.train_s
            .map(|t| format!(" in {t:.1} s"))
            .unwrap_or_default(),
        run.dir.display(),
        other_cpu.unwrap_or_default()
    )
}
