//! Which recordings the crowd statistics of a dataset scene are made of.
//!
//! The rule (`--part auto`, the default): for a dataset `bench simulate` wrote (its card's
//! `provenance.generator` starts with `bench simulate`), every part of the split joined back
//! into the one simulated run ([`StatsPart::All`]); for any other dataset (ETH/UCY, the eth
//! true-rate variant), the scene's test part, which in the leave-one-scene-out splits is the
//! full recording(s) of that scene's camera ([`StatsPart::Test`]). `all` takes the parts that
//! exist and joins the pieces of each recording (`x_train` + `x_val` + `x` → `x`).

use serde::Serialize;

use super::join_parts;
use crate::data::{DataError, Dataset, Part, Recording};

/// Which part of a scene's split to measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum StatsPart {
    /// `all` for a synthetic dataset, `test` otherwise (see the module doc).
    Auto,
    Train,
    Val,
    Test,
    /// Every part that exists, the pieces of each recording joined.
    All,
}

impl StatsPart {
    pub fn name(self) -> &'static str {
        match self {
            StatsPart::Auto => "auto",
            StatsPart::Train => "train",
            StatsPart::Val => "val",
            StatsPart::Test => "test",
            StatsPart::All => "all",
        }
    }
}

/// The recordings of one dataset scene that a statistic is computed on, and how they were
/// chosen.
#[derive(Debug, Clone)]
pub struct StatsInput {
    /// The dataset's root directory.
    pub dataset: String,
    pub scene: String,
    /// The part used (never `Auto`).
    pub part: StatsPart,
    pub recordings: Vec<Recording>,
}

/// Whether `bench simulate` wrote the dataset (its card says so).
pub fn is_synthetic(ds: &Dataset) -> bool {
    ds.card
        .extra
        .get("provenance")
        .and_then(|p| p.get("generator"))
        .and_then(|g| g.as_str())
        .is_some_and(|g| g.starts_with("bench simulate"))
}

/// Loads the recordings of `scene` (default: the dataset's only scene) under the rule of the
/// module doc.
pub fn load_stats_input(
    ds: &Dataset,
    scene: Option<&str>,
    part: StatsPart,
) -> Result<StatsInput, DataError> {
    let scenes = ds.scenes();
    let scene = match scene {
        Some(s) => s.to_string(),
        None if scenes.len() == 1 => scenes[0].clone(),
        None => {
            return Err(DataError::NoScene {
                dataset: ds.root.display().to_string(),
                scene: "(none given: pass --scene)".into(),
                known: scenes,
            });
        }
    };
    ds.scene(&scene)?;
    let part = match part {
        StatsPart::Auto if is_synthetic(ds) => StatsPart::All,
        StatsPart::Auto => StatsPart::Test,
        p => p,
    };
    let recordings = match part {
        StatsPart::Train => ds.load(&scene, Part::Train)?,
        StatsPart::Val => ds.load(&scene, Part::Val)?,
        StatsPart::Test | StatsPart::Auto => ds.load(&scene, Part::Test)?,
        StatsPart::All => {
            let mut recs = Vec::new();
            for p in [Part::Train, Part::Val, Part::Test] {
                if ds.root.join("splits").join(&scene).join(p.name()).is_dir() {
                    recs.extend(ds.load(&scene, p)?);
                }
            }
            if recs.is_empty() {
                return Err(DataError::Empty {
                    path: ds.root.join("splits").join(&scene).display().to_string(),
                });
            }
            join_parts(recs)
        }
    };
    Ok(StatsInput {
        dataset: ds.root.display().to_string(),
        scene,
        part,
        recordings,
    })
}
