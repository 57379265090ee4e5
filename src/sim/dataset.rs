//! Writes a simulation run as a dataset directory (the layout of `data::dataset`):
//!
//! ```text
//! <out>/dataset.json                               card: format, scene, provenance, statistics
//! <out>/splits/<name>/train/<name>_train.txt       first `split.train` of the recorded time
//! <out>/splits/<name>/val/<name>_val.txt           next `split.val`
//! <out>/splits/<name>/test/<name>.txt              last `split.test`
//! <out>/obstacles/<name>.json                      the scenario's obstacles
//! <out>/scene.svg, scene.png                       picture of obstacles and tracks (plotters)
//! ```
//!
//! Everything is written into a temporary sibling directory which is then renamed into place,
//! so a failed or killed run never leaves a partial dataset at `<out>`.

use std::path::{Path, PathBuf};

use serde_json::json;

use super::SimOutput;
use crate::data::Row;
use crate::data::ethucy::format_trajectories;
use crate::geometry::ObstacleFile;
use crate::scenario::Scenario;

/// Errors writing a dataset.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The OS error is printed once, in the message (it is not also the error's source).
    #[error("{path}: cannot write: {cause}")]
    Io {
        path: PathBuf,
        cause: std::io::Error,
    },
    #[error(
        "{path}: exists and is neither empty nor a synthetic dataset that bench simulate wrote (its dataset.json names the generator); expected a new directory or an earlier synthetic dataset to replace (a real dataset is never replaced)"
    )]
    Occupied { path: PathBuf },
}

/// Whether `dir` may be replaced by a dataset: it has a name (not `.`), and does not exist, is an
/// empty directory, or holds a dataset that `bench simulate` wrote (its card's
/// `provenance.generator`). Anything else, a real dataset included, is refused, never deleted.
pub fn replaceable(dir: &Path) -> bool {
    if crate::fsutil::dir_parts(dir).is_none() {
        return false;
    }
    if !dir.exists() {
        return true;
    }
    if !dir.is_dir() {
        return false;
    }
    written_by_simulate(&dir.join("dataset.json"))
        || std::fs::read_dir(dir).is_ok_and(|mut entries| entries.next().is_none())
}

/// Whether the card at `card` says `bench simulate` wrote its dataset.
fn written_by_simulate(card: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(card) else {
        return false;
    };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
        return false;
    };
    v["provenance"]["generator"]
        .as_str()
        .is_some_and(|g| g.starts_with(GENERATOR))
}

/// The card's `provenance.generator` of every dataset `bench simulate` writes.
pub const GENERATOR: &str = "bench simulate";

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError + '_ {
    move |cause| WriteError::Io {
        path: path.to_path_buf(),
        cause,
    }
}

/// The frame ranges `[start, end)` of train, val and test for `samples` recorded samples.
pub fn split_frames(sc: &Scenario, samples: i64) -> [(i64, i64); 3] {
    let n_train = (samples as f64 * sc.split.train).round() as i64;
    let n_val = (samples as f64 * sc.split.val).round() as i64;
    let a = n_train.min(samples);
    let b = (n_train + n_val).min(samples);
    [(0, a * 10), (a * 10, b * 10), (b * 10, samples * 10)]
}

/// The files of the dataset: (relative path, bytes).
pub fn dataset_files(sc: &Scenario, out: &SimOutput) -> Vec<(PathBuf, Vec<u8>)> {
    let name = &sc.name;
    let rec = &out.recording;
    let samples = rec.frames().last().map_or(0, |f| f / 10 + 1);
    let ranges = split_frames(sc, samples);
    let parts = [
        ("train", format!("{name}_train.txt")),
        ("val", format!("{name}_val.txt")),
        ("test", format!("{name}.txt")),
    ];
    let mut files = Vec::new();
    let mut split_card = serde_json::Map::new();
    for ((part, file), (lo, hi)) in parts.iter().zip(ranges) {
        let rows: Vec<Row> = rec
            .rows
            .iter()
            .filter(|r| r.frame >= lo && r.frame < hi)
            .copied()
            .collect();
        let peds: std::collections::BTreeSet<i64> = rows.iter().map(|r| r.ped).collect();
        split_card.insert(
            part.to_string(),
            json!({"frames": [lo, hi], "rows": rows.len(), "pedestrians": peds.len()}),
        );
        files.push((
            Path::new("splits").join(name).join(part).join(file),
            format_trajectories(&rows).into_bytes(),
        ));
    }
    let obstacles = ObstacleFile {
        description: Some(format!(
            "obstacles of scenario {name} (world frame, metres), copied from the scenario file"
        )),
        obstacles: sc.obstacle_specs.clone(),
    };
    let obstacles_rel = format!("obstacles/{name}.json");
    files.push((
        PathBuf::from(&obstacles_rel),
        (serde_json::to_string_pretty(&obstacles).unwrap_or_default() + "\n").into_bytes(),
    ));
    let t = &sc.timing;
    let f = &sc.social_force;
    let mut simulation = json!({"dt_s": t.dt_s, "warmup_s": t.warmup_s, "duration_s": t.duration_s, "record_step_s": t.record_step_s, "stuck_after_s": t.stuck_after_s});
    // Written only when set, so the cards of scenarios without noise keep their bytes.
    if t.position_noise_m > 0.0 {
        simulation["position_noise_m"] = json!(t.position_noise_m);
    }
    if t.position_noise_spread > 0.0 {
        simulation["position_noise_spread"] = json!(t.position_noise_spread);
    }
    let card = json!({
        "name": name,
        "description": sc.description,
        "format": {
            "columns": "frame_id ped_id x y",
            "separator": "tab",
            "frame_step": 10,
            "dt_s": t.record_step_s,
            "units": "metres"
        },
        "scenes": {
            name.as_str(): {
                "camera": name,
                "test": [name],
                "real": sc.real,
                "protocol": {"obs": sc.protocol.obs, "pred": sc.protocol.pred},
                "split": {"train": sc.split.train, "val": sc.split.val, "test": sc.split.test},
            }
        },
        "cameras": {name.as_str(): {"obstacles": obstacles_rel, "bounds": {"min": sc.bounds.min, "max": sc.bounds.max}}},
        "recordings": {name.as_str(): {"camera": name, "frames": samples, "rows": rec.rows.len(), "pedestrians": rec.num_peds()}},
        "provenance": {
            "generator": format!("{GENERATOR} (crowdbench social-force simulator, rapier2d 0.36.1)"),
            "crowdbench_version": crate::VERSION,
            "simulator_revision": crate::sim::REVISION,
            "scenario": sc.name,
            "scenario_file": sc.path.file_name().map(|n| n.to_string_lossy().into_owned()),
            "scenario_sha256": sc.sha256,
            "seed": sc.seed,
            "simulation": simulation,
            "social_force": {
                "tau_s": f.tau_s, "v_max_factor": f.v_max_factor, "ped_v0_m2_s2": f.ped_v0_m2_s2,
                "ped_sigma_m": f.ped_sigma_m, "ped_step_s": f.ped_step_s,
                "obstacle_u0_m2_s2": f.obstacle_u0_m2_s2, "obstacle_r_m": f.obstacle_r_m,
                "fov_deg": f.fov_deg, "fov_outside_weight": f.fov_outside_weight,
                "group_cohesion_m_s2": f.group_cohesion_m_s2
            }
        },
        "statistics": {
            "run": out.stats,
            "speed": out.speed,
            "split": split_card,
        }
    });
    files.push((
        PathBuf::from("dataset.json"),
        (serde_json::to_string_pretty(&card).unwrap_or_default() + "\n").into_bytes(),
    ));
    let (svg, png) = scene_picture(sc, rec);
    files.push((PathBuf::from("scene.svg"), svg.into_bytes()));
    files.push((PathBuf::from("scene.png"), png));
    files
}

/// The dataset's picture: obstacles and every recorded track (plotters). A failure to draw
/// leaves the picture empty rather than the dataset unwritten.
fn scene_picture(sc: &Scenario, rec: &crate::data::Recording) -> (String, Vec<u8>) {
    let plot = crate::report::figures::scene::SceneTracks {
        title: format!("{}: obstacles and every recorded track", sc.name),
        obstacles: &sc.obstacles,
        tracks: crate::report::figures::scene::track_pieces(std::slice::from_ref(rec)),
    };
    crate::report::figures::render_bytes(&plot, "scene").unwrap_or_default()
}

/// Writes the dataset to `out_dir`: into `.<name>.tmp-<pid>` beside it first, then renamed into
/// place (`crate::fsutil::replace_dir`: an existing dataset is replaced only once the new one is
/// complete, and a kill between the renames is recovered by the next writer). A directory that is
/// neither empty nor a dataset `bench simulate` wrote is refused.
pub fn write_dataset(out_dir: &Path, sc: &Scenario, out: &SimOutput) -> Result<(), WriteError> {
    if !replaceable(out_dir) {
        return Err(WriteError::Occupied {
            path: out_dir.to_path_buf(),
        });
    }
    let files = dataset_files(sc, out);
    crate::fsutil::replace_dir(
        out_dir,
        |tmp| {
            // Errors name the dataset's own path, not the temporary directory.
            for (rel, bytes) in &files {
                let path = tmp.join(rel);
                let named = out_dir.join(rel);
                if let Some(d) = path.parent() {
                    std::fs::create_dir_all(d).map_err(io(&named))?;
                }
                std::fs::write(&path, bytes).map_err(io(&named))?;
            }
            Ok(())
        },
        |p, cause| WriteError::Io {
            path: p.to_path_buf(),
            cause,
        },
    )
}
