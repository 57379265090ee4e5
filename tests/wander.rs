//! Wandering (`social_force.wander_deg`, `sim::wander`): walkers' paths bend smoothly, they do
//! not jitter, everybody still arrives, and a scene without it simulates exactly as before.

use std::path::Path;

use crowdbench::data::stats::{Summary, crowd_stats};
use crowdbench::scenario::parse_scenario;
use crowdbench::sim::{SimOutput, simulate};

/// Walkers crossing an open 40 m × 16 m square from its west side to its east side.
fn square(social_force: &str) -> String {
    format!(
        r#"{{"name": "square", "seed": 5,
        "bounds": {{"min": [0, 0], "max": [40, 16]}},
        "flows": [{{"origin": {{"rect": [0.5, 4, 1.5, 12]}}, "destination": {{"rect": [39, 0, 40, 16]}},
                   "rate_per_min": 12, "speed": {{"mean_m_s": 1.3, "std_m_s": 0.1}}}}],
        "social_force": {{{social_force}}},
        "simulation": {{"duration_s": 300, "stuck_after_s": 10}}}}"#
    )
}

/// The summary of the crowd statistic `name` of a run's recording.
fn stat(o: &SimOutput, name: &str) -> Summary {
    crowd_stats(std::slice::from_ref(&o.recording))
        .get(name)
        .unwrap()
        .summary
        .clone()
}

fn run(social_force: &str) -> SimOutput {
    let sc = parse_scenario(Path::new("square.json"), square(social_force).as_bytes())
        .unwrap_or_else(|e| panic!("{e}"));
    simulate(&sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn wandering_bends_paths_smoothly_and_everyone_arrives() {
    let straight = run("");
    let wander = run(r#""wander_deg": 15"#);
    let (s0, s1) = (
        stat(&straight, "straightness_8s"),
        stat(&wander, "straightness_8s"),
    );
    let (t0, t1) = (stat(&straight, "turn_deg"), stat(&wander, "turn_deg"));
    println!("straightness {s0:?} → {s1:?}\nturn {t0:?} → {t1:?}");
    // Without it a lone crossing is a straight line; with it, 8 s stretches bend.
    assert!(s0.p5.unwrap() > 0.995, "{s0:?}");
    assert!(s1.mean.unwrap() < 0.995 && s1.p5.unwrap() < 0.985, "{s1:?}");
    // Smooth: the median turn per 0.4 s step stays a small fraction of the 15° spread.
    assert!(t1.p50.unwrap() < 2.0, "{t1:?}");
    // Everyone still arrives.
    for o in [&straight, &wander] {
        assert!(o.stats.finished >= 40, "{:?}", o.stats);
        assert_eq!(o.stats.stuck, 0, "{:?}", o.stats);
    }
}

#[test]
fn wandering_is_deterministic_and_off_means_as_before() {
    let a = run(r#""wander_deg": 15"#);
    let b = run(r#""wander_deg": 15"#);
    assert_eq!(a.recording.rows, b.recording.rows);
    // Its stream is drawn only when it is on: 0 gives the bytes of a scene without the key.
    let off = run(r#""wander_deg": 0"#);
    let absent = run("");
    assert_eq!(off.recording.rows, absent.recording.rows);
    assert_ne!(a.recording.rows, absent.recording.rows);
}

/// By turns (`wander_turns`): a held heading, re-aimed now and then. Paths bend about as much
/// over 8 s as with the smooth drift of the same spread, but most steps do not turn at all,
/// so the median turn per step is far below the smooth drift's; the big turns are the
/// re-aims (the p95).
#[test]
fn wandering_by_turns_runs_straight_between_turns() {
    let smooth = run(r#""wander_deg": 15, "wander_tau_s": 8"#);
    let turns = run(r#""wander_deg": 15, "wander_tau_s": 8, "wander_turns": true"#);
    let straight = run("");
    let (ts, tt, t0) = (
        stat(&smooth, "turn_deg"),
        stat(&turns, "turn_deg"),
        stat(&straight, "turn_deg"),
    );
    let st = stat(&turns, "straightness_8s");
    println!("turn: smooth {ts:?}\nturns {tt:?}\nstraight {t0:?}\nstraightness by turns {st:?}");
    assert!(st.mean.unwrap() < 0.995 && st.p5.unwrap() < 0.985, "{st:?}");
    assert!(
        tt.p50.unwrap() < 0.5 * ts.p50.unwrap(),
        "median turn per step by turns {tt:?}, smooth {ts:?}"
    );
    assert!(tt.p95.unwrap() > 2.0 * t0.p95.unwrap(), "{tt:?} vs {t0:?}");
    assert!(turns.stats.finished >= 40, "{:?}", turns.stats);
    assert_eq!(turns.stats.stuck, 0, "{:?}", turns.stats);
    // Deterministic, and a different walk from the smooth drift's.
    let again = run(r#""wander_deg": 15, "wander_tau_s": 8, "wander_turns": true"#);
    assert_eq!(turns.recording.rows, again.recording.rows);
    assert_ne!(turns.recording.rows, smooth.recording.rows);
}

/// Pairs walk straight between turns too: a group's members re-aim together (the same draws,
/// each from its own field's direction), so the cohesion term has nothing to pull back between
/// turns, and the pairs' median turn per step stays well below the smooth drift's.
#[test]
fn companions_walk_straight_between_turns() {
    let scenario = |turns: bool| {
        format!(
            r#"{{"name": "pairs", "seed": 9,
            "bounds": {{"min": [0, 0], "max": [40, 16]}},
            "flows": [{{"origin": {{"rect": [0.5, 4, 1.5, 12]}}, "destination": {{"rect": [39, 0, 40, 16]}},
                       "rate_per_min": 4, "speed": {{"mean_m_s": 1.3, "std_m_s": 0.1}},
                       "groups": {{"fraction": 1.0, "size": [2, 2]}}}}],
            "social_force": {{"wander_deg": 15, "wander_tau_s": 8, "wander_turns": {turns}}},
            "simulation": {{"duration_s": 300, "stuck_after_s": 10}}}}"#
        )
    };
    let median_turn = |turns: bool| {
        let sc = parse_scenario(Path::new("pairs.json"), scenario(turns).as_bytes())
            .unwrap_or_else(|e| panic!("{e}"));
        let o = simulate(&sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            o.stats.finished >= 20 && o.stats.stuck == 0,
            "{:?}",
            o.stats
        );
        stat(&o, "turn_deg").p50.unwrap()
    };
    let (smooth, turns) = (median_turn(false), median_turn(true));
    println!("pairs' median turn per step: smooth {smooth}°, by turns {turns}°");
    assert!(turns < 0.5 * smooth, "by turns {turns}°, smooth {smooth}°");
}
