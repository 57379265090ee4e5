//! Calibration: `bench calibrate` on a real scene writes a valid, reproducible scenario whose
//! simulated crowd matches the fitted figures; the simulator's annotation noise touches only
//! walkers' written positions.

use std::path::Path;
use std::process::Command;

use crowdbench::calibrate::targets_of;
use crowdbench::data::stats::crowd_stats;
use crowdbench::scenario::{load_scenario, parse_scenario};
use crowdbench::sim::simulate;

fn bench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bench"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("run bench")
}

/// A walker crossing a street beside two people standing, with `noise` m of annotation noise.
fn street(noise: f64) -> String {
    format!(
        r#"{{"name": "noise", "seed": 3,
        "bounds": {{"min": [0, 0], "max": [20, 6]}},
        "flows": [{{"origin": {{"rect": [0.5, 2.9, 0.6, 3.1]}}, "destination": {{"rect": [19, 0, 20, 6]}},
                   "initial_count": 1, "speed": {{"mean_m_s": 1.3, "std_m_s": 0}}}}],
        "standing_groups": [{{"center": [10, 5.0], "count": 2}}],
        "simulation": {{"duration_s": 12, "position_noise_m": {noise}}}}}"#
    )
}

#[test]
fn annotation_noise_moves_only_walkers_written_positions() {
    let run = |noise: f64| {
        let sc = parse_scenario(Path::new("noise.json"), street(noise).as_bytes())
            .unwrap_or_else(|e| panic!("{e}"));
        simulate(&sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"))
    };
    let (clean, noisy) = (run(0.0), run(0.03));
    let (a, b) = (&clean.recording.rows, &noisy.recording.rows);
    assert_eq!(a.len(), b.len());
    // The walker is the pedestrian whose clean track goes somewhere; the standers do not move.
    let tracks = clean.recording.tracks();
    let walker_id = *tracks
        .iter()
        .find(|(_, t)| t.last().map_or(0.0, |l| l.1[0] - t[0].1[0]) > 5.0)
        .expect("a walker")
        .0;
    assert_eq!(tracks.len(), 3);
    let (mut walker, mut stander) = (Vec::new(), 0.0f64);
    for (r, s) in a.iter().zip(b) {
        assert_eq!((r.frame, r.ped), (s.frame, s.ped));
        let d = [s.x - r.x, s.y - r.y];
        if r.ped == walker_id {
            walker.extend(d);
        } else {
            stander = stander.max(d[0].abs().max(d[1].abs()));
        }
    }
    assert_eq!(stander, 0.0, "standing people are written without noise");
    let n = walker.len() as f64;
    let mean = walker.iter().sum::<f64>() / n;
    let sd = (walker.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!(n >= 40.0, "{n} walker coordinates");
    assert!(
        mean.abs() < 0.015 && (sd - 0.03).abs() < 0.01,
        "mean {mean}, sd {sd}"
    );
}

/// Walkers crossing a street at 40 a minute for 60 s, with `noise` m of annotation noise
/// (0: the key left out) spread between walkers by `spread` (`None`: the key left out).
fn crossing(noise: f64, spread: Option<f64>) -> crowdbench::sim::SimOutput {
    let mut keys = String::new();
    if noise > 0.0 {
        keys += &format!(r#", "position_noise_m": {noise}"#);
    }
    if let Some(s) = spread {
        keys += &format!(r#", "position_noise_spread": {s}"#);
    }
    let text = format!(
        r#"{{"name": "spread", "seed": 5,
        "bounds": {{"min": [0, 0], "max": [20, 6]}},
        "flows": [{{"origin": {{"rect": [0, 0.5, 1, 5.5]}}, "destination": {{"rect": [19, 0, 20, 6]}},
                   "rate_per_min": 40, "speed": {{"mean_m_s": 1.3, "std_m_s": 0}}}}],
        "simulation": {{"duration_s": 60{keys}}}}}"#
    );
    let sc =
        parse_scenario(Path::new("spread.json"), text.as_bytes()).unwrap_or_else(|e| panic!("{e}"));
    simulate(&sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"))
}

/// Each walker's RMS offset of its noisy written positions from the noise-free ones.
fn per_walker_noise(
    clean: &crowdbench::sim::SimOutput,
    noisy: &crowdbench::sim::SimOutput,
) -> Vec<f64> {
    let mut sums: std::collections::BTreeMap<i64, (f64, usize)> = Default::default();
    let (a, b) = (&clean.recording.rows, &noisy.recording.rows);
    assert_eq!(a.len(), b.len());
    for (r, s) in a.iter().zip(b) {
        assert_eq!((r.frame, r.ped), (s.frame, s.ped), "the motion is the same");
        let e = sums.entry(r.ped).or_default();
        e.0 += (s.x - r.x).powi(2) + (s.y - r.y).powi(2);
        e.1 += 2;
    }
    sums.values()
        .filter(|(_, n)| *n >= 20)
        .map(|(s, n)| (s / *n as f64).sqrt())
        .collect()
}

#[test]
fn the_noise_spread_scales_each_walkers_noise_and_nothing_else() {
    // The key at 0 is the key left out, to the byte.
    let plain = crossing(0.03, None);
    assert_eq!(
        crossing(0.03, Some(0.0)).recording.rows,
        plain.recording.rows
    );
    let clean = crossing(0.0, None);
    let cv = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt() / m
    };
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let one = per_walker_noise(&clean, &plain);
    let spread = per_walker_noise(&clean, &crossing(0.03, Some(0.75)));
    assert!(one.len() >= 20, "{} walkers", one.len());
    // One level: every walker's RMS offset is the 3 cm, up to its samples' chance (about
    // 1/sqrt(2n) ≈ 0.1 of it); spread at 0.75, the walkers differ by far more, and the RMS over
    // all walkers stays about 3 cm (E[scale²] = 1).
    assert!(cv(&one) < 0.15, "one level: cv {}", cv(&one));
    assert!(cv(&spread) > 0.5, "spread: cv {}", cv(&spread));
    assert!((rms(&one) - 0.03).abs() < 0.003, "{}", rms(&one));
    assert!((rms(&spread) - 0.03).abs() < 0.012, "{}", rms(&spread));
}

/// A 10-minute counterflow street named `name` with 4 cm of annotation noise spread between
/// walkers by `spread` (0: one level).
fn rough_street(name: &str, spread: f64) -> String {
    let key = if spread > 0.0 {
        format!(r#", "position_noise_spread": {spread}"#)
    } else {
        String::new()
    };
    format!(
        r#"{{"name": "{name}", "seed": 11,
        "bounds": {{"min": [0, 0], "max": [24, 8]}},
        "flows": [
          {{"origin": {{"rect": [0, 1, 1, 7]}}, "destination": {{"rect": [23, 1, 24, 7]}}, "rate_per_min": 20}},
          {{"origin": {{"rect": [23, 1, 24, 7]}}, "destination": {{"rect": [0, 1, 1, 7]}}, "rate_per_min": 20}}],
        "simulation": {{"duration_s": 600, "position_noise_m": 0.04{key}}}}}"#
    )
}

/// `rough_street(name, spread)` simulated in `dir`, then `bench calibrate` fitted to it (one
/// round, `duration_s` simulated) with `extra` arguments; returns the written scenario's path.
fn calibrate_street(
    dir: &Path,
    name: &str,
    spread: f64,
    duration_s: &str,
    extra: &[&str],
) -> std::path::PathBuf {
    let path = |p: &Path| p.to_str().expect("utf-8").to_string();
    let sc = dir.join(format!("{name}_{spread}.json"));
    let data = dir.join(format!("{name}_{spread}"));
    let out = dir.join(format!("{name}_{spread}_fit.json"));
    std::fs::write(&sc, rough_street(name, spread)).expect("write");
    let r = bench(&["simulate", &path(&sc), "--out", &path(&data)]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (data, out_s) = (path(&data), path(&out));
    let mut args = vec![
        "calibrate",
        "--dataset",
        &data,
        "--scene",
        name,
        "--out",
        &out_s,
        "--rounds",
        "1",
        "--duration-s",
        duration_s,
    ];
    args.extend_from_slice(extra);
    let r = bench(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    out
}

#[test]
fn calibration_finds_the_noise_spread_of_a_crowd_that_has_one_and_none_where_there_is_none() {
    // Each "real" crowd is a simulation whose noise is known; `bench calibrate` fitted to its
    // test part keeps one level for the crowd with one level and writes a spread for the crowd
    // with a spread of 0.75 (it chose 0.5 of the three tried when this was written: scores
    // 2.727 one level, 2.457 / 1.974 / 2.107 for 0.25 / 0.5 / 0.75; with one level 0.917
    // against 1.218 / 2.187 / 3.444).
    let dir = tempfile::tempdir().expect("tempdir");
    let fit = |spread: f64| {
        let report = dir.path().join(format!("fit_{spread}.report.json"));
        let report_s = report.to_str().expect("utf-8");
        let out = calibrate_street(dir.path(), "hotel", spread, "600", &["--json", report_s]);
        let doc: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&report).expect("report")).expect("json");
        let trials = doc["noise_spread"].as_array().expect("trials").clone();
        let written = load_scenario(&out).unwrap_or_else(|e| panic!("{e}"));
        (trials, written.timing.position_noise_spread)
    };
    let (flat, flat_spread) = fit(0.0);
    assert_eq!(flat.len(), 4, "{flat:?}");
    assert_eq!(flat[0]["spread"], 0.0);
    assert_eq!(flat[0]["chosen"], true, "{flat:?}");
    assert_eq!(flat_spread, 0.0);
    let (rough, rough_spread) = fit(0.75);
    let chosen: Vec<_> = rough.iter().filter(|t| t["chosen"] == true).collect();
    assert_eq!(chosen.len(), 1, "{rough:?}");
    assert!(rough_spread >= 0.5, "{rough:?}");
    assert_eq!(chosen[0]["spread"].as_f64(), Some(rough_spread));
    let score = |t: &serde_json::Value| t["score"].as_f64().expect("score");
    assert!(score(chosen[0]) < score(&rough[0]), "{rough:?}");
}

#[test]
fn with_steering_the_calibration_writes_the_closest_eligible_steering_or_the_defaults() {
    // A counterflow street walks with the repulsion, so `--steering` searches every pair of
    // the grid but the defaults, three seeds each; at most one is written, eligible and closer
    // over its seeds than the defaults, and the file carries its values (when this was
    // written: τ 0.3 s with V0 3 m²/s², mean motion miss 0.992 against the defaults' 1.024).
    let dir = tempfile::tempdir().expect("tempdir");
    let report = dir.path().join("steered.report.json");
    let report_s = report.to_str().expect("utf-8");
    let out = calibrate_street(
        dir.path(),
        "street",
        0.0,
        "600",
        &["--steering", "--json", report_s],
    );
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&report).expect("report")).expect("json");
    let chosen_avoidance: Vec<_> = doc["avoidance"]
        .as_array()
        .expect("avoidances")
        .iter()
        .filter(|a| a["chosen"] == true)
        .map(|a| a["avoidance"].clone())
        .collect();
    assert_eq!(chosen_avoidance, [serde_json::json!("repulsion")]);
    let trials = doc["steering"].as_array().expect("steering trials");
    assert_eq!(trials.len(), 11, "{trials:?}");
    let defaults = doc["steering_defaults_score"]["motion_miss"]
        .as_f64()
        .expect("defaults' score");
    let chosen: Vec<_> = trials.iter().filter(|t| t["chosen"] == true).collect();
    assert!(chosen.len() <= 1, "{trials:?}");
    let written: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&out).expect("written")).expect("json");
    let force = &written["social_force"];
    let description = written["description"].as_str().expect("description");
    assert!(description.contains(" --steering"), "{description}");
    match chosen.first() {
        Some(t) => {
            assert_eq!(t["eligible"], true, "{t:?}");
            assert!(t["motion_miss"].as_f64().expect("miss") < defaults, "{t:?}");
            assert_eq!(force["tau_s"].as_f64().unwrap_or(0.5), t["tau_s"]);
            assert_eq!(force["ped_v0_m2_s2"].as_f64().unwrap_or(2.1), t["v0_m2_s2"]);
        }
        None => assert!(force.get("tau_s").is_none() && force.get("ped_v0_m2_s2").is_none()),
    }
}

#[test]
fn a_scene_of_another_dataset_calibrates_without_a_benchmark_scene_to_pair() {
    // `real` pairs a scenario with an ETH/UCY scene for `bench run`; a dataset of one's own
    // has none, and its calibrated scenario leaves the key out (it used to name the scene and
    // fail its own validation).
    let dir = tempfile::tempdir().expect("tempdir");
    let out = calibrate_street(dir.path(), "street", 0.0, "60", &[]);
    let out_s = out.to_str().expect("utf-8");
    let written = load_scenario(&out).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(written.real, None);
    let run = bench(&["run", out_s]);
    assert_eq!(run.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&run.stderr).contains("real: missing"),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

#[test]
fn calibrating_hotel_writes_a_valid_reproducible_scenario_that_matches_the_fit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("hotel.json");
    let out_s = out.to_str().expect("utf-8");
    let r = bench(&["calibrate", "--scene", "hotel", "--out", out_s]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let first = std::fs::read(&out).expect("written");
    // Outside scenarios/ no `$schema` points at a schema that is not there.
    assert!(!String::from_utf8_lossy(&first).contains("$schema"));
    // The same command again replaces its own file with the same bytes.
    let report = dir.path().join("hotel.report.json");
    let report_s = report.to_str().expect("utf-8");
    let r = bench(&[
        "calibrate",
        "--scene",
        "hotel",
        "--out",
        out_s,
        "--json",
        report_s,
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(std::fs::read(&out).expect("written"), first);
    // Without `--steering` the repulsion's steering is not searched, and the file keeps
    // Helbing & Molnár's relaxation time and strength.
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&report).expect("report")).expect("json");
    assert_eq!(
        doc["steering"],
        serde_json::json!([]),
        "{}",
        doc["steering"]
    );
    assert!(doc["steering_defaults_score"].is_null());
    let written: serde_json::Value = serde_json::from_slice(&first).expect("scenario json");
    let force = &written["social_force"];
    assert!(force.get("tau_s").is_none() && force.get("ped_v0_m2_s2").is_none());
    let v = bench(&["validate", out_s]);
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    // Simulated, it walks at the real median walking speed (1.476 m/s) within 7.5 %, with
    // people in view as in the real scene within 25 %, and carries BIWI's annotation noise;
    // the fit's miss over its three figures (the sum of |ln(synthetic / real)| that picks its
    // round) is below 0.3. The kept round trades the figures against each other: 1.496 m/s,
    // miss 0.237, with bodies separated to touching; 1.550 m/s (+5.0 %), 3.46 people and
    // standing 0.256, miss 0.248, with the overlap bound's 1 mm skin (sim::REVISION 1);
    // 1.547 m/s (+4.8 %), 3.58 people, standing 0.222, miss 0.072, since every pair of
    // regions with 3 tracks is a flow (29 flows instead of 12).
    let sc = load_scenario(&out).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(sc.real.as_deref(), Some("hotel"));
    assert!(sc.timing.position_noise_m > 0.02 && sc.timing.position_noise_m < 0.04);
    let sim = simulate(&sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let got = targets_of(&crowd_stats(&[sim.recording]));
    assert!((got.walking_p50_m_s / 1.476 - 1.0).abs() < 0.075, "{got:?}");
    assert!((got.people_per_frame / 3.62 - 1.0).abs() < 0.25, "{got:?}");
    let miss = (got.walking_p50_m_s / 1.476).ln().abs()
        + (got.people_per_frame / 3.62).ln().abs()
        + (got.standing_share / 0.219).ln().abs();
    assert!(miss < 0.3, "miss {miss}, {got:?}");
}

#[test]
fn calibrate_never_replaces_a_file_it_did_not_write() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("mine.json");
    std::fs::write(&out, "{\"name\": \"mine\"}\n").expect("write");
    let r = bench(&[
        "calibrate",
        "--scene",
        "hotel",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("was not written by `bench calibrate`"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&out).expect("kept"),
        "{\"name\": \"mine\"}\n"
    );
    let r = bench(&["calibrate", "--scene", "nowhere"]);
    assert_eq!(
        r.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
}

#[test]
fn every_route_seen_is_a_flow_at_one_track() {
    // zara1's whole recording (its split's test part, as `bench calibrate` reads it): at the
    // default 3 tracks per flow its 1–2-track routes are left out, at 1 only the walker who
    // begins and ends in one region is.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let ds =
        crowdbench::data::Dataset::open(root.join("datasets/eth_ucy").to_str().unwrap()).unwrap();
    let recs = ds.load("zara1", crowdbench::data::Part::Test).unwrap();
    let (three, one) = (
        crowdbench::calibrate::measure(&recs, crowdbench::calibrate::MIN_FLOW_TRACKS),
        crowdbench::calibrate::measure(&recs, 1),
    );
    assert_eq!(three.walkers, 148);
    assert_eq!((three.walkers_left_out, one.walkers_left_out), (16, 1));
    assert!(one.flows.len() > three.flows.len());
    // Every walker of a kept route is in a flow: 132 at 3 tracks, 147 at 1.
    let tracks =
        |m: &crowdbench::calibrate::Measured| -> usize { m.flows.iter().map(|f| f.tracks).sum() };
    assert_eq!((tracks(&three), tracks(&one)), (132, 147));
}

#[test]
fn with_dwell_by_duration_the_fit_lengthens_the_stays_and_keeps_the_stoppers_seen() {
    // A street whose walkers stop at a spot in the middle: calibrated once as by default (the
    // dwelling factor on the share of stoppers) and once with `--dwell-by duration` (on their
    // stays). One measurement, two files: the default keeps the stays seen and scales the
    // share, the other keeps the share seen and scales both ends of the stays alike.
    let dir = tempfile::tempdir().expect("tempdir");
    let path = |p: &Path| p.to_str().expect("utf-8").to_string();
    let sc = dir.path().join("street.json");
    let data = dir.path().join("street");
    std::fs::write(
        &sc,
        r#"{"name": "street", "seed": 5, "bounds": {"min": [0, 0], "max": [24, 8]},
        "flows": [
          {"origin": {"rect": [0, 1, 1, 7]}, "destination": {"rect": [23, 1, 24, 7]}, "rate_per_min": 12,
           "dwell": {"fraction": 0.3, "spots": [[12, 4]], "duration_s": [6, 60]}},
          {"origin": {"rect": [23, 1, 24, 7]}, "destination": {"rect": [0, 1, 1, 7]}, "rate_per_min": 12}],
        "simulation": {"duration_s": 600}}"#,
    )
    .expect("write");
    let r = bench(&["simulate", &path(&sc), "--out", &path(&data)]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let fit = |by: &str| {
        let out = dir.path().join(format!("fit_{by}.json"));
        let report = dir.path().join(format!("fit_{by}.report.json"));
        let r = bench(&[
            "calibrate",
            "--dataset",
            &path(&data),
            "--scene",
            "street",
            "--out",
            &path(&out),
            "--rounds",
            "2",
            "--duration-s",
            "600",
            "--dwell-by",
            by,
            "--json",
            &path(&report),
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let doc: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&report).expect("report")).expect("json");
        let written: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&out).expect("scenario")).expect("json");
        (doc, written)
    };
    let (share_doc, share) = fit("share");
    let (dur_doc, dur) = fit("duration");
    assert_eq!(
        share_doc["measured"], dur_doc["measured"],
        "one measurement"
    );
    // The flow with the most stoppers (the test part's entries and exits are clustered into
    // a few flows each way); the written flows are in the measured order.
    let flows = share_doc["measured"]["flows"].as_array().expect("flows");
    let frac = |f: &serde_json::Value| f["dwell_fraction"].as_f64().unwrap();
    let k = (0..flows.len())
        .max_by(|&a, &b| frac(&flows[a]).total_cmp(&frac(&flows[b])))
        .expect("a flow");
    let (m_frac, m_s) = (frac(&flows[k]), &flows[k]["dwell_s"]);
    assert!(m_frac > 0.1, "{flows:?}");
    let dwell = |w: &serde_json::Value| w["flows"][k]["dwell"].clone();
    let (ds, dd) = (dwell(&share), dwell(&dur));
    // Default: the stays seen, the share scaled by the factor its description names.
    assert_eq!(&ds["duration_s"], m_s);
    let described = |w: &serde_json::Value| w["description"].as_str().unwrap().to_string();
    let factor = |text: &str, key: &str| -> f64 {
        let at = text
            .find(key)
            .unwrap_or_else(|| panic!("no `{key}` in {text}"));
        let rest = &text[at + key.len()..];
        rest[..rest
            .find(|c: char| c != '.' && !c.is_ascii_digit())
            .unwrap()]
            .parse()
            .unwrap()
    };
    assert!(!described(&share).contains("--dwell-by"));
    assert!(described(&share).contains("(visits, their rates × "));
    let g = factor(&described(&share), "dwelling share × ");
    let want = (m_frac * g).min(1.0);
    // The file's share is rounded to 0.001, and so is the description's factor.
    let slack = 5e-4 + m_frac * 5e-4 + 1e-9;
    assert!(
        (ds["fraction"].as_f64().unwrap() - want).abs() <= slack,
        "{ds} vs {m_frac} × {g}"
    );
    // Duration: the share seen, both ends of the stays scaled by the factor its description
    // names (the kept round's; a stay is rounded to 0.1 s).
    assert!(
        (dd["fraction"].as_f64().unwrap() - m_frac).abs() < 6e-4,
        "{dd} vs {m_frac}"
    );
    assert!(described(&dur).contains("--dwell-by duration"));
    assert!(described(&dur).contains("(visits, their stays × "));
    let f = factor(&described(&dur), "stays × ");
    assert!((f - 1.0).abs() > 0.01, "the fit moved the stays: {f}");
    for k in 0..2 {
        let (got, seen) = (
            dd["duration_s"][k].as_f64().unwrap(),
            m_s[k].as_f64().unwrap(),
        );
        assert!(
            (got - seen * f).abs() <= 0.05 + seen * 5e-4,
            "{dd} vs {m_s} × {f}"
        );
    }
}
