//! `bench train --augment`: the train part of another dataset (a synthetic crowd `bench
//! simulate` wrote) added to a split's training recordings, and what is refused because it
//! would put the held-out scene's data into training or mix time scales.
//!
//! Refused, each a usage error (exit 2) that names the `--augment` value:
//! - a dataset given twice, or the dataset trained on itself;
//! - a dataset of more than one scene: a leave-one-out dataset's train parts together cover
//!   every scene's recordings (the test part of the run's own scene included), and each
//!   recording would come in several times;
//! - a crowd fitted to the held-out scene (its scene card's `real`, as `bench calibrate --scene
//!   S` writes it), or a recording whose bytes (SHA-256) are one of the split's own recordings
//!   (a renamed copy of the real data);
//! - another sample step (`format.dt_s`, `format.frame_step`): windows are a fixed number of
//!   steps, so a crowd recorded every 0.2 s would be learned at the wrong speed;
//! - a card name that cannot name a directory (the run goes to `…_with_<name>`).

use std::collections::BTreeSet;
use std::path::PathBuf;

use super::PipelineError;
use crate::data::{Dataset, Part, Recording};

/// The datasets added to a split's training recordings.
#[derive(Debug, Clone, Default)]
pub struct Augmentation {
    /// Their card names, in the order given (`run.json`'s `augment`).
    pub names: Vec<String>,
    /// Their train parts' recordings.
    pub train: Vec<Recording>,
}

fn refuse(spec: &str, why: String) -> PipelineError {
    PipelineError::Usage(format!("--augment {spec}: {why}"))
}

impl Augmentation {
    /// Where a run with it goes by default ([`augmented_dir`]).
    pub fn dir(&self, canonical: PathBuf) -> PathBuf {
        augmented_dir(canonical, &self.names)
    }
}

/// `<canonical>_with_<a>+<b>` for a run whose training data adds the datasets named `names`,
/// beside the run on the split alone, so it never takes (or is taken for) that run's place.
pub fn augmented_dir(canonical: PathBuf, names: &[String]) -> PathBuf {
    if names.is_empty() {
        return canonical;
    }
    super::draws::beside(&canonical, &format!("_with_{}", names.join("+")))
}

/// The real scene a dataset's only scene was fitted to (its card's `real`, as `bench calibrate
/// --scene S` writes it).
fn fitted_to(ds: &Dataset, scene: &str) -> Result<Option<String>, PipelineError> {
    Ok(ds
        .scene(scene)?
        .extra
        .get("real")
        .and_then(|r| r.as_str())
        .map(str::to_string))
}

/// Opens and checks the `--augment` datasets `specs` (names under datasets/ or directories)
/// for a run on the `scene` split of `trained`, whose train and val parts (`split`) the caller
/// has loaded already (module doc).
pub fn augmentation(
    trained: &Dataset,
    scene: &str,
    split: &[&[Recording]],
    specs: &[String],
) -> Result<Augmentation, PipelineError> {
    let mut out = Augmentation::default();
    if specs.is_empty() {
        return Ok(out);
    }
    // The bytes of every recording of the split: its train and val parts, and its test part.
    let test = trained.load(scene, Part::Test)?;
    let own: BTreeSet<&str> = split
        .iter()
        .flat_map(|part| part.iter())
        .chain(&test)
        .map(|r| r.provenance.sha256.as_str())
        .collect();
    for spec in specs {
        let ds = Dataset::open(spec).map_err(|e| refuse(spec, e.to_string()))?;
        let name = ds.card.name.clone();
        check_card(spec, &ds, trained, scene, &out.names)?;
        let only = ds.scenes().remove(0);
        let recs = ds.load(&only, Part::Train).map_err(|e| {
            refuse(
                spec,
                format!("{e}; expected a dataset with a train part, as `bench simulate` writes"),
            )
        })?;
        if let Some(r) = recs
            .iter()
            .find(|r| own.contains(r.provenance.sha256.as_str()))
        {
            return Err(refuse(
                spec,
                format!(
                    "recording `{}` has the same bytes (SHA-256 {}) as one of the `{scene}` split's own recordings; expected data not taken from {}",
                    r.name, r.provenance.sha256, trained.card.name
                ),
            ));
        }
        out.train.extend(recs);
        out.names.push(name);
    }
    Ok(out)
}

/// The `--augment` datasets of a table (`bench table --augment`), each with the real scene its
/// card pairs it with (`real`, as `bench calibrate --scene S` writes it): the table leaves a
/// dataset out of the runs held out for that scene, and adds it to every other split's. The
/// full checks are made per run ([`augmentation`]); this reads the names and refuses a
/// dataset that cannot be opened, or one of more than one scene.
pub fn table_sources(
    specs: &[String],
) -> Result<Vec<(super::job::AugmentSource, Option<String>)>, PipelineError> {
    specs
        .iter()
        .map(|spec| {
            let ds = Dataset::open(spec).map_err(|e| refuse(spec, e.to_string()))?;
            let scenes = ds.scenes();
            let [only] = &scenes[..] else {
                return Err(refuse(
                    spec,
                    format!(
                        "{} has {} scenes; expected a dataset of one scene, as `bench simulate` writes",
                        ds.card.name,
                        scenes.len()
                    ),
                ));
            };
            let real = fitted_to(&ds, only)?;
            let source = super::job::AugmentSource {
                spec: spec.clone(),
                name: ds.card.name.clone(),
            };
            Ok((source, real))
        })
        .collect()
}

/// The card's checks: name, scenes, what it was fitted to, its sample step.
fn check_card(
    spec: &str,
    ds: &Dataset,
    trained: &Dataset,
    scene: &str,
    seen: &[String],
) -> Result<(), PipelineError> {
    let name = &ds.card.name;
    let fits_a_directory = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if !fits_a_directory {
        return Err(refuse(
            spec,
            format!(
                "the card's name {name:?} cannot name the run's directory; expected letters, digits, `_`, `-` and `.`"
            ),
        ));
    }
    if seen.contains(name) {
        return Err(refuse(
            spec,
            format!("`{name}` is given twice; expected each dataset once"),
        ));
    }
    if *name == trained.card.name {
        return Err(refuse(
            spec,
            format!(
                "found the dataset trained on ({name}); expected another dataset, e.g. a synthetic one from `bench simulate`"
            ),
        ));
    }
    let scenes = ds.scenes();
    if scenes.len() != 1 {
        return Err(refuse(
            spec,
            format!(
                "{name} has {} scenes ({}); expected a dataset of one scene, as `bench simulate` writes (the train parts of a leave-one-out dataset hold every scene's recordings)",
                scenes.len(),
                scenes.join(", ")
            ),
        ));
    }
    if fitted_to(ds, &scenes[0])?.as_deref() == Some(scene) {
        return Err(refuse(
            spec,
            format!(
                "scene `{}` is a crowd fitted to the real `{scene}` (its card's `real`), the scene this run is held out for; expected a dataset not made from `{scene}`",
                scenes[0]
            ),
        ));
    }
    let (a, b) = (&ds.card.format, &trained.card.format);
    if a.dt_s != b.dt_s || a.frame_step != b.frame_step {
        return Err(refuse(
            spec,
            format!(
                "recorded every {} s ({} frames a step), {} every {} s ({} frames); expected the same sample step, since windows are a fixed number of steps",
                a.dt_s, a.frame_step, trained.card.name, b.dt_s, b.frame_step
            ),
        ));
    }
    Ok(())
}
