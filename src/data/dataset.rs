//! A dataset directory: its card (`dataset.json`), its leave-one-scene-out splits and the
//! obstacles of each camera.
//!
//! Layout (ETH/UCY and every synthetic dataset `bench simulate` writes):
//!
//! ```text
//! <root>/dataset.json                     the card (format, scenes, cameras, recordings, provenance)
//! <root>/splits/<scene>/{train,val,test}/*.txt   4-column trajectory files
//! <root>/obstacles/<camera>.json          obstacles in the JSON obstacle format
//! ```
//!
//! A split file `<recording>[_train|_val].txt` takes the obstacles of its recording's camera
//! (`recordings.<recording>.camera` → `cameras.<camera>.obstacles`), so a hotel test window and a
//! hotel training window see the same bench.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::DataError;
use super::ethucy::read_recording;
use super::recording::Recording;
use crate::geometry::load_obstacles;

/// The trajectory file format a dataset uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryFormat {
    /// Always `"frame_id ped_id x y"`.
    pub columns: String,
    pub separator: String,
    /// Frames between consecutive samples of a pedestrian.
    pub frame_step: i64,
    /// Seconds per frame step.
    pub dt_s: f64,
    pub units: String,
}

/// One evaluation scene (a leave-one-out split).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneCard {
    /// The camera whose obstacles the test recordings use.
    pub camera: String,
    /// Recordings of the test part.
    pub test: Vec<String>,
    /// Everything else documented about the scene (axes, caveats, measured obstacle fit).
    #[serde(flatten)]
    pub extra: BTreeMap<String, serde_json::Value>,
}

/// One camera (a physical place with one obstacle set).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraCard {
    /// Obstacle file, relative to the dataset root.
    pub obstacles: String,
    #[serde(flatten)]
    pub extra: BTreeMap<String, serde_json::Value>,
}

/// One source recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordingCard {
    pub camera: String,
    #[serde(flatten)]
    pub extra: BTreeMap<String, serde_json::Value>,
}

/// The dataset card, `dataset.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetCard {
    pub name: String,
    pub format: TrajectoryFormat,
    pub scenes: BTreeMap<String, SceneCard>,
    pub cameras: BTreeMap<String, CameraCard>,
    pub recordings: BTreeMap<String, RecordingCard>,
    /// Provenance, licence, citation, statistics: documentation, carried through unchanged.
    #[serde(flatten)]
    pub extra: BTreeMap<String, serde_json::Value>,
}

/// Which part of a split.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    Train,
    Val,
    Test,
}

impl Part {
    pub fn name(self) -> &'static str {
        match self {
            Part::Train => "train",
            Part::Val => "val",
            Part::Test => "test",
        }
    }
}

/// An opened dataset directory.
#[derive(Debug, Clone)]
pub struct Dataset {
    pub root: PathBuf,
    pub card: DatasetCard,
}

/// The recording a split file belongs to: its stem without `_train` / `_val`.
pub fn recording_of(stem: &str) -> &str {
    stem.strip_suffix("_train")
        .or_else(|| stem.strip_suffix("_val"))
        .unwrap_or(stem)
}

impl Dataset {
    /// Opens `name_or_path`: a directory holding a `dataset.json`; else, for a bare name,
    /// `<root>/<name>` or `<root>/synthetic/<name>` (where `bench simulate` writes), `<root>`
    /// being `$CROWDBENCH_DATASETS` when set, else `datasets` under the working directory. Never
    /// a directory the user did not point at: commands print the path they used.
    pub fn open(name_or_path: &str) -> Result<Dataset, DataError> {
        let direct = PathBuf::from(name_or_path);
        let bare =
            !name_or_path.contains(['/', '\\']) && name_or_path != "." && name_or_path != "..";
        let mut candidates = vec![direct];
        if bare {
            let root = std::env::var_os("CROWDBENCH_DATASETS")
                .map(PathBuf::from)
                .unwrap_or_else(|| PathBuf::from("datasets"));
            candidates.push(root.join(name_or_path));
            candidates.push(root.join("synthetic").join(name_or_path));
        }
        let root = candidates
            .iter()
            .find(|p| p.join("dataset.json").is_file())
            .cloned()
            .ok_or_else(|| DataError::NoDataset {
                name: name_or_path.to_string(),
                tried: candidates
                    .iter()
                    .map(|p| p.join("dataset.json").display().to_string())
                    .collect(),
            })?;
        Self::open_dir(&root)
    }

    /// Opens the dataset whose card is `root/dataset.json`.
    pub fn open_dir(root: &Path) -> Result<Dataset, DataError> {
        let path = root.join("dataset.json");
        let text = std::fs::read_to_string(&path).map_err(|cause| DataError::Io {
            path: path.display().to_string(),
            cause,
        })?;
        let card: DatasetCard =
            serde_json::from_str(text.trim_start_matches('\u{feff}')).map_err(|e| {
                DataError::Json {
                    path: path.display().to_string(),
                    line: e.line(),
                    column: e.column(),
                    message: crate::error::json_message(&e),
                }
            })?;
        let f = &card.format;
        if f.frame_step < 1 {
            return Err(DataError::Invalid {
                path: path.display().to_string(),
                field: "format.frame_step".into(),
                value: f.frame_step.to_string(),
                expected: "a whole number of frames ≥ 1 between a pedestrian's samples".into(),
            });
        }
        if !(f.dt_s.is_finite() && f.dt_s > 0.0 && f.dt_s <= 3600.0) {
            return Err(DataError::Invalid {
                path: path.display().to_string(),
                field: "format.dt_s".into(),
                value: f.dt_s.to_string(),
                expected: "the seconds between a pedestrian's samples, > 0 (0.4 for ETH/UCY)"
                    .into(),
            });
        }
        for (scene, s) in &card.scenes {
            if !card.cameras.contains_key(&s.camera) {
                return Err(DataError::Invalid {
                    path: path.display().to_string(),
                    field: format!("scenes.{scene}.camera"),
                    value: s.camera.clone(),
                    expected: format!(
                        "one of the cameras {:?}",
                        card.cameras.keys().collect::<Vec<_>>()
                    ),
                });
            }
        }
        Ok(Dataset {
            root: root.to_path_buf(),
            card,
        })
    }

    /// The dataset's scene names (sorted).
    pub fn scenes(&self) -> Vec<String> {
        self.card.scenes.keys().cloned().collect()
    }

    /// Checks that `scene` exists.
    pub fn scene(&self, scene: &str) -> Result<&SceneCard, DataError> {
        self.card
            .scenes
            .get(scene)
            .ok_or_else(|| DataError::NoScene {
                dataset: self.root.display().to_string(),
                scene: scene.to_string(),
                known: self.scenes(),
            })
    }

    /// The trajectory files of one part of a scene's split, sorted by name.
    pub fn split_files(&self, scene: &str, part: Part) -> Result<Vec<PathBuf>, DataError> {
        self.scene(scene)?;
        let dir = self.root.join("splits").join(scene).join(part.name());
        let entries = std::fs::read_dir(&dir).map_err(|cause| DataError::Io {
            path: dir.display().to_string(),
            cause,
        })?;
        // Regular files only (a FIFO or a device would block or never end), `.txt` in any case.
        let mut files: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension()
                    .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case("txt"))
                    && std::fs::metadata(p).is_ok_and(|m| m.file_type().is_file())
            })
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(DataError::Empty {
                path: dir.display().to_string(),
            });
        }
        Ok(files)
    }

    /// The obstacle file of a recording (by its split-file stem).
    pub fn obstacles_path(&self, stem: &str) -> Result<PathBuf, DataError> {
        let card_path = self.root.join("dataset.json");
        let rec = recording_of(stem);
        let r = self
            .card
            .recordings
            .get(rec)
            .ok_or_else(|| DataError::Invalid {
                path: card_path.display().to_string(),
                field: format!("recordings.{rec}"),
                value: "missing".into(),
                expected: format!("an entry naming the camera of split file {stem}.txt"),
            })?;
        let cam = self
            .card
            .cameras
            .get(&r.camera)
            .ok_or_else(|| DataError::Invalid {
                path: card_path.display().to_string(),
                field: format!("recordings.{rec}.camera"),
                value: r.camera.clone(),
                expected: "one of the cameras listed under `cameras`".into(),
            })?;
        Ok(self.root.join(&cam.obstacles))
    }

    /// Loads one part of a scene's split: every file as a `Recording` with its camera's
    /// obstacles.
    pub fn load(&self, scene: &str, part: Part) -> Result<Vec<Recording>, DataError> {
        let fmt = &self.card.format;
        let mut cache: BTreeMap<PathBuf, Vec<crate::geometry::Obstacle>> = BTreeMap::new();
        self.split_files(scene, part)?
            .iter()
            .map(|f| {
                let mut rec = read_recording(f, fmt.frame_step, fmt.dt_s)?;
                let obs_path = self.obstacles_path(&rec.name)?;
                if !cache.contains_key(&obs_path) {
                    let o = load_obstacles(&obs_path)?;
                    cache.insert(obs_path.clone(), o);
                }
                rec.obstacles = cache[&obs_path].clone();
                Ok(rec)
            })
            .collect()
    }
}
