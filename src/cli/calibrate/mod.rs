//! `bench calibrate --scene S [--dataset D] [--out FILE] [--rounds N] [--dwell-by W]
//! [--json FILE]`: fits a scenario to a real scene (`crate::calibrate`) and writes it as a
//! scenario file; prints what was measured, the fit and the crowd statistics of the result
//! beside the real ones.

mod printout;

use super::{UsageError, outln};
use printout::summary;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use crate::calibrate::spec::DwellFit;
use crate::calibrate::{CalibrateRequest, calibrate};
use crate::data::Dataset;
use crate::data::stats::{StatsPart, load_stats_input};
use crate::geometry::ObstacleFile;
use crate::geometry::spec::parse_json;

/// The description of every file this command writes starts so (an existing `--out` is
/// replaced only if it does).
const MARK: &str = "Calibrated by `bench calibrate";
/// `--seed` and `--rounds` when not given (left out of the command the description quotes).
const DEFAULT_SEED: u64 = 7;
const DEFAULT_ROUNDS: usize = 4;

#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// Dataset name under datasets/ (eth_ucy, eth_true_rate) or a dataset directory.
    #[arg(long, default_value = "eth_ucy")]
    pub dataset: String,
    /// The real scene: its whole recording (the test part of its split) is read.
    #[arg(long)]
    pub scene: String,
    /// Scenario file to write (default: scenarios/calibrated/<scene>.json; for a dataset other
    /// than eth_ucy, scenarios/calibrated/<dataset>_<scene>.json).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Scenario name (default: the file's stem + `_calibrated`).
    #[arg(long)]
    pub name: Option<String>,
    /// Seed of the scenario (and of the fit's simulations).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Fit rounds: each simulates the scenario and corrects the speed, rate and dwelling factors;
    /// the closest round is written.
    #[arg(long, default_value_t = DEFAULT_ROUNDS)]
    pub rounds: usize,
    /// Simulated seconds (60–3600; default: the real recording's length). The crowd is fitted
    /// at this length; a longer run gives more windows to train and test on.
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Also fit bursty arrivals (`flows[].bursts`) to the real variance of the people in view.
    /// Off by default: on hotel it matched that variance but doubled CVM's error on the
    /// synthetic test part (README, "Calibrated scenes").
    #[arg(long)]
    pub bursts: bool,
    /// Also search the repulsion's relaxation time and strength (`social_force.tau_s`,
    /// `ped_v0_m2_s2`) after the waves, where the scene walks with the repulsion. Off by
    /// default: of the shipped scenes it changed hotel's only, which `hotel_like` is written
    /// with (every crowd distance within 0.25 on three seeds; its models transfer as well as
    /// the unsteered crowd's once the synthetic epochs are raised; docs/calibration.md, "The
    /// repulsion's steering").
    #[arg(long)]
    pub steering: bool,
    /// Also write the measurements, the fit and the statistics as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Tracks an (entry, exit) pair needs to become a flow (at least 1). Pairs with fewer are
    /// not simulated; their walkers' time in view goes to the kept flows' rates. 1 simulates
    /// every route seen, at a rate from as few as one arrival (calibrated/zara1's file).
    #[arg(long, default_value_t = crate::calibrate::MIN_FLOW_TRACKS)]
    pub min_flow_tracks: usize,
    /// What the fit's dwelling factor scales to reach the real standing share: `share`, the
    /// share of walkers who stop at a dwell spot (and the visits' rates), or `duration`, their
    /// stays, as many stopping as were seen (zara_like's file: its share fit sent 1.75 times
    /// the real stoppers on detours to their spots; docs/calibration.md, "Stays, not
    /// stoppers").
    #[arg(long, value_enum, default_value_t = DwellFit::Share)]
    pub dwell_by: DwellFit,
}

fn refuse_foreign(out: &std::path::Path) -> anyhow::Result<()> {
    let Ok(text) = std::fs::read_to_string(out) else {
        return Ok(());
    };
    let ours = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v["description"].as_str().map(|d| d.starts_with(MARK)))
        .unwrap_or(false);
    if ours {
        Ok(())
    } else {
        Err(UsageError(format!(
            "{}: exists and was not written by `bench calibrate`; choose another --out (it is not replaced)",
            out.display()
        ))
        .into())
    }
}

/// The command line that writes what `a` asks for, as the description quotes it (the
/// defaults left out).
fn command_of(a: &CalibrateArgs) -> String {
    let mut c = String::from("bench calibrate");
    if a.dataset != "eth_ucy" {
        c += &format!(" --dataset {}", a.dataset);
    }
    c += &format!(" --scene {}", a.scene);
    if let Some(out) = &a.out {
        c += &format!(" --out {}", out.display());
    }
    if let Some(name) = &a.name {
        c += &format!(" --name {name}");
    }
    if a.seed != DEFAULT_SEED {
        c += &format!(" --seed {}", a.seed);
    }
    if a.rounds != DEFAULT_ROUNDS {
        c += &format!(" --rounds {}", a.rounds);
    }
    if let Some(d) = a.duration_s {
        c += &format!(" --duration-s {d}");
    }
    if a.bursts {
        c += " --bursts";
    }
    if a.steering {
        c += " --steering";
    }
    if a.min_flow_tracks != crate::calibrate::MIN_FLOW_TRACKS {
        c += &format!(" --min-flow-tracks {}", a.min_flow_tracks);
    }
    if a.dwell_by == DwellFit::Duration {
        c += " --dwell-by duration";
    }
    c
}

/// The `$schema` reference of a scenario written to `out`: the committed schema relative to
/// the file when it is written into `scenarios/` or a folder of it, nothing elsewhere (an
/// editor would not find it).
fn schema_ref(out: &std::path::Path) -> Option<String> {
    let schemas = std::fs::canonicalize("scenarios").ok()?;
    let dir = std::fs::canonicalize(out.parent().filter(|d| !d.as_os_str().is_empty())?).ok()?;
    let below = dir.strip_prefix(&schemas).ok()?;
    let up = "../".repeat(below.components().count());
    Some(format!("{up}scenario.schema.json"))
}

/// The numeric arguments' checks, before anything is read.
fn check_args(a: &CalibrateArgs) -> Result<(), UsageError> {
    super::at_least_one("--min-flow-tracks", a.min_flow_tracks, "1 track per flow")?;
    if let Some(d) = a.duration_s
        && !(60.0..=3600.0).contains(&d)
    {
        return Err(UsageError(format!(
            "--duration-s {d}: expected 60 to 3600 simulated seconds"
        )));
    }
    Ok(())
}

pub fn run(a: CalibrateArgs) -> anyhow::Result<ExitCode> {
    check_args(&a)?;
    let ds =
        Dataset::open(&a.dataset).with_context(|| format!("loading --dataset {}", a.dataset))?;
    let input = load_stats_input(&ds, Some(&a.scene), StatsPart::Test)?;
    let first = input
        .recordings
        .first()
        .ok_or_else(|| UsageError(format!("scene {}: no recording", a.scene)))?;
    let obs_path = ds.obstacles_path(&first.name)?;
    let text = std::fs::read_to_string(&obs_path)
        .with_context(|| format!("reading {}", obs_path.display()))?;
    let obstacles: ObstacleFile = parse_json(&obs_path, &text)?;
    // Scenes of other datasets (eth_true_rate's eth) get the dataset's name in front, so they
    // do not take the benchmark scene's file.
    let stem = if ds.card.name == "eth_ucy" {
        a.scene.clone()
    } else {
        format!("{}_{}", ds.card.name, a.scene)
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("scenarios/calibrated/{stem}.json")));
    refuse_foreign(&out)?;
    let name = a.name.clone().unwrap_or(format!("{stem}_calibrated"));
    let files: Vec<&str> = input.recordings.iter().map(|r| r.name.as_str()).collect();
    let command = command_of(&a);
    let req = CalibrateRequest {
        command: &command,
        scene: &a.scene,
        name: &name,
        source: format!("{} {}", a.dataset, files.join(" + ")),
        seed: a.seed,
        rounds: a.rounds,
        duration_s: a.duration_s,
        bursts: a.bursts,
        steering: a.steering,
        path: &out,
        min_flow_tracks: a.min_flow_tracks,
        dwell_by: a.dwell_by,
    };
    let mut c = calibrate(&input.recordings, obstacles.obstacles, &req)?;
    outln!("{}", summary(&c));
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    c.spec.schema = schema_ref(&out);
    let text = serde_json::to_string_pretty(&c.spec)? + "\n";
    crate::fsutil::write_atomic(&out, text.as_bytes())
        .with_context(|| format!("writing {}", out.display()))?;
    eprintln!("wrote {}", out.display());
    if let Some(path) = &a.json {
        let doc = json!({
            "crowdbench_version": crate::VERSION,
            "dataset": a.dataset,
            "scene": a.scene,
            "min_flow_tracks": a.min_flow_tracks,
            "dwell_by": a.dwell_by,
            "scenario": out,
            "measured": c.measured,
            "fit": c.fit,
            "avoidance": c.avoidance,
            "wander": c.wander,
            "waves": c.waves,
            "waves_steady_score": c.waves_steady_score,
            "steering": c.steering,
            "steering_defaults_score": c.steering_defaults_score,
            "noise_spread": c.noise,
            "real": c.real,
            "real_stats": c.real_stats.stats,
        });
        crate::fsutil::write_atomic(
            path,
            (serde_json::to_string_pretty(&doc)? + "\n").as_bytes(),
        )
        .with_context(|| format!("writing {}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
