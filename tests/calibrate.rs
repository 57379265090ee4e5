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
    let r = bench(&["calibrate", "--scene", "hotel", "--out", out_s]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(std::fs::read(&out).expect("written"), first);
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
