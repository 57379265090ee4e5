//! Wandering (`social_force.wander_deg`, `sim::wander`): walkers' paths bend smoothly, they do
//! not jitter, everybody still arrives, and a scene without it simulates exactly as before.

use std::path::Path;

use crowdbench::data::stats::crowd_stats;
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

fn run(social_force: &str) -> SimOutput {
    let sc = parse_scenario(Path::new("square.json"), square(social_force).as_bytes())
        .unwrap_or_else(|e| panic!("{e}"));
    simulate(&sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn wandering_bends_paths_smoothly_and_everyone_arrives() {
    let straight = run("");
    let wander = run(r#""wander_deg": 15"#);
    let stat = |o: &SimOutput, name: &str| {
        crowd_stats(std::slice::from_ref(&o.recording))
            .get(name)
            .unwrap()
            .summary
            .clone()
    };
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
