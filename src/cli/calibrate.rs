//! `bench calibrate --scene S [--dataset D] [--out FILE] [--rounds N] [--json FILE]`: fits a
//! scenario to a real scene (`crate::calibrate`) and writes it as a scenario file; prints what
//! was measured, the fit and the crowd statistics of the result beside the real ones.

use super::{UsageError, outln};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use crate::calibrate::{CalibrateRequest, Calibration, calibrate, waves};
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
    /// Also write the measurements, the fit and the statistics as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Tracks an (entry, exit) pair needs to become a flow (at least 1). Pairs with fewer are
    /// not simulated; their walkers' time in view goes to the kept flows' rates. 1 simulates
    /// every route seen, at a rate from as few as one arrival (calibrated/zara1's file).
    #[arg(long, default_value_t = crate::calibrate::MIN_FLOW_TRACKS)]
    pub min_flow_tracks: usize,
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

fn summary(c: &Calibration) -> String {
    let m = &c.measured;
    let mut s = format!(
        "read: {} tracks over {:.0} s ({} walkers, {} standers; {} walkers in no kept flow), annotation noise {:.4} m from {} walking samples\n\n| flow | origin | destination | tracks | rate /min | speed m/s | groups | dwell share | dwell s | pauses /min |\n| --- | --- | --- | ---: | ---: | --- | ---: | ---: | --- | ---: |\n",
        m.tracks,
        m.recorded_s,
        m.walkers,
        m.standers,
        m.walkers_left_out,
        m.noise_m,
        m.noise_samples
    );
    let r = |x: [f64; 4]| format!("[{:.1}, {:.1}, {:.1}, {:.1}]", x[0], x[1], x[2], x[3]);
    for (i, f) in m.flows.iter().enumerate() {
        s.push_str(&format!(
            "| flow_{i} | {} | {} | {} | {:.2} | {:.2} ± {:.2} | {:.2} | {:.2} | {:.1}–{:.1} | {:.2} |\n",
            r(f.origin),
            r(f.destination),
            f.tracks,
            f.rate_per_min,
            f.speed_mean_m_s,
            f.speed_std_m_s,
            f.group_fraction,
            f.dwell_fraction,
            f.dwell_s[0],
            f.dwell_s[1],
            f.pause_rate_per_min
        ));
    }
    if !m.visits.is_empty() {
        s.push_str("\n| visit | place | square | standers | rate /min | groups | stay s | standing on average |\n| --- | --- | --- | ---: | ---: | ---: | --- | ---: |\n");
    }
    for (i, v) in m.visits.iter().enumerate() {
        s.push_str(&format!(
            "| visit_{i} | [{:.2}, {:.2}] | {} | {} | {:.2} | {:.2} | {:.1}–{:.1} | {:.2} |\n",
            v.place[0],
            v.place[1],
            r(v.region),
            v.tracks,
            v.rate_per_min,
            v.group_fraction,
            v.stay_s[0],
            v.stay_s[1],
            v.mean_standing
        ));
    }
    s.push_str(&choices(c));
    s.push_str(&fit_rounds(c));
    s
}

/// The avoidances, drifts, arrival waves and noise spreads tried, the written ones marked.
fn choices(c: &Calibration) -> String {
    let mut s = String::new();
    s.push_str("\navoidance (each fitted; motion miss: sum of W1/σ over turning, acceleration, straightness and neighbour distance):\n");
    for a in &c.avoidance {
        s.push_str(&format!(
            "  {}: fit miss {:.3}, motion miss {:.3}{}\n",
            a.avoidance.name(),
            a.fit_miss,
            a.motion_miss,
            if a.chosen { "  (written)" } else { "" }
        ));
    }
    s.push_str("\nwandering at the written avoidance (one simulation each at its fitted factors; the closest refitted):\n");
    for w in &c.wander {
        s.push_str(&format!(
            "  {:.0}°{}: motion miss {:.3}, band medians {:.2}° past the 1° tolerance{}{}{}\n",
            w.wander_deg,
            if w.turns { " by turns" } else { " smooth" },
            w.motion_miss,
            w.band_p50_excess_deg,
            if w.eligible { "" } else { " (not eligible)" },
            w.refit_motion_miss
                .map(|m| format!(", refitted {m:.3}"))
                .unwrap_or_default(),
            if w.chosen { "  (written)" } else { "" }
        ));
    }
    if !c.wander.iter().any(|w| w.chosen) {
        s.push_str("  none written: no eligible drift came closer than walking straight (after its refit)\n");
    }
    s.push_str(&format!("\narrival waves ({} simulations each at the fitted factors, seeds from the scenario's; score: their mean motion miss + people per frame W1/σ; the closest refitted at the scenario's seed):\n", waves::WAVE_SEEDS));
    if c.waves.is_empty() {
        s.push_str("  not tried: the fitted crowd's people per frame vary at least as much as the real ones\n");
    }
    if let Some(steady) = c.waves_steady_score {
        s.push_str(&format!("  steady rates: score {steady:.3}\n"));
    }
    for w in &c.waves {
        s.push_str(&format!(
            "  {}: score {:.3} ({:.3} at the scenario's seed), people per frame variance / mean {:.2}{}{}\n",
            waves::describe(w.shape),
            w.score,
            w.first_score,
            w.dispersion,
            w.refit_score
                .map(|m| format!(", refitted {m:.3}"))
                .unwrap_or_default(),
            match (w.chosen, w.refit_score) {
                (true, Some(r)) if r < w.first_score => "  (written, refitted)",
                (true, _) => "  (written at the factors fitted without waves)",
                _ => "",
            }
        ));
    }
    if !c.waves.is_empty() && !c.waves.iter().any(|w| w.chosen) {
        s.push_str("  none written: no waves came closer than steady rates\n");
    }
    s.push_str(&noise_spreads(c));
    s
}

/// The annotation noise's spreads between walkers tried, the written one marked.
fn noise_spreads(c: &Calibration) -> String {
    let mut s = String::from(
        "\nannotation noise spread between walkers (one simulation each of the written scenario; score: motion miss + speed W1/σ):\n",
    );
    if c.noise.is_empty() {
        s.push_str("  not tried: no annotation noise is written\n");
    }
    for n in &c.noise {
        s.push_str(&format!(
            "  log-spread {}{}: score {:.3}{}\n",
            n.spread,
            if n.spread == 0.0 {
                " (one level for every walker)"
            } else {
                ""
            },
            n.score,
            if n.chosen { "  (written)" } else { "" }
        ));
    }
    s
}

/// The written scenario's fit rounds.
fn fit_rounds(c: &Calibration) -> String {
    let t = |x: &crate::calibrate::Targets| {
        format!(
            "walking {:.3} m/s, {:.2} people per frame (variance / mean {:.2}), standing {:.3}",
            x.walking_p50_m_s, x.people_per_frame, x.people_dispersion, x.standing_share
        )
    };
    let mut s = format!("\nfit of the written one (real: {}):\n", t(&c.real));
    for (k, f) in c.fit.iter().enumerate() {
        s.push_str(&format!(
            "  round {}: speed × {:.3}, rate × {:.3}, dwelling × {:.3}, bursts of {:.3} → {} (miss {:.3})\n",
            k + 1,
            f.speed_scale,
            f.rate_scale,
            f.dwell_scale,
            f.burst_size,
            t(&f.got),
            f.miss
        ));
    }
    s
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
    if a.min_flow_tracks != crate::calibrate::MIN_FLOW_TRACKS {
        c += &format!(" --min-flow-tracks {}", a.min_flow_tracks);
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
        path: &out,
        min_flow_tracks: a.min_flow_tracks,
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
            "scenario": out,
            "measured": c.measured,
            "fit": c.fit,
            "avoidance": c.avoidance,
            "wander": c.wander,
            "waves": c.waves,
            "waves_steady_score": c.waves_steady_score,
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
