//! Anticipatory avoidance in the simulator (`social_force.anticipation_k_m2_s2`): two walkers
//! meeting head-on in a street start to give way earlier, and companions walking side by side
//! are left alone.

use std::path::Path;

use crowdbench::data::Recording;
use crowdbench::data::stats::turn_angle_deg;
use crowdbench::scenario::parse_scenario;
use crowdbench::sim::simulate;

/// Two walkers in a 30 m × 8 m street: `flows` is each one's (origin, destination) rect.
fn street(
    name: &str,
    seed: u64,
    flows: [([f64; 4], [f64; 4]); 2],
    social_force: &str,
    duration_s: f64,
) -> String {
    let flow = |(o, d): ([f64; 4], [f64; 4])| {
        format!(
            r#"{{"origin": {{"rect": {o:?}}}, "destination": {{"rect": {d:?}}},
                "initial_count": 1, "speed": {{"mean_m_s": 1.3, "std_m_s": 0}}}}"#
        )
    };
    format!(
        r#"{{"name": "{name}", "seed": {seed},
        "bounds": {{"min": [0, 0], "max": [30, 8]}},
        "flows": [{}, {}],
        "social_force": {social_force},
        "simulation": {{"duration_s": {duration_s}}}}}"#,
        flow(flows[0]),
        flow(flows[1])
    )
}

/// One walker from the west and one from the east, 0.1 m off each other's line.
fn head_on(social_force: &str) -> String {
    street(
        "head_on",
        1,
        [
            ([0.5, 3.95, 0.6, 4.0], [29.0, 0.0, 30.0, 8.0]),
            ([29.4, 4.05, 29.5, 4.1], [0.0, 0.0, 1.0, 8.0]),
        ],
        social_force,
        30.0,
    )
}

/// The recording of the scenario `text` (named `name` in messages), simulated.
fn recorded(name: &str, text: &str) -> Recording {
    let sc = parse_scenario(Path::new(name), text.as_bytes()).unwrap_or_else(|e| panic!("{e}"));
    simulate(&sc, &mut |_, _| {})
        .unwrap_or_else(|e| panic!("{e}"))
        .recording
}

/// The pair's lateral (y) separation at the first sample where they are at most `dx` apart
/// along the street, and their closest distance over the run.
fn meeting(social_force: &str, dx: f64) -> (f64, f64) {
    let rows = &recorded("head_on.json", &head_on(social_force)).rows;
    let mut frames: Vec<i64> = rows.iter().map(|r| r.frame).collect();
    frames.sort_unstable();
    frames.dedup();
    let (mut lateral, mut closest) = (None, f64::INFINITY);
    for f in frames {
        let at: Vec<_> = rows.iter().filter(|r| r.frame == f).collect();
        if at.len() != 2 {
            continue;
        }
        let (ddx, ddy) = ((at[0].x - at[1].x).abs(), (at[0].y - at[1].y).abs());
        closest = closest.min(ddx.hypot(ddy));
        if lateral.is_none() && ddx <= dx {
            lateral = Some(ddy);
        }
    }
    (lateral.expect("they meet"), closest)
}

#[test]
fn anticipation_gives_way_earlier_in_a_head_on_meeting() {
    // The elliptical repulsion alone, weak (V0 0.25 m²/s², the calibrated scenes' until 2026-12-22): the
    // pair do not move apart sideways before they are 2 m apart, then step aside at the last
    // moment. With anticipation they start 4 m apart and give way gradually (measured: lateral
    // separation 0.198 m initially; at 3 m apart 0.198 without, 0.248 with anticipation).
    let weak = r#"{"ped_v0_m2_s2": 0.25}"#;
    let anticipating =
        r#"{"ped_v0_m2_s2": 0.25, "anticipation_k_m2_s2": 0.5, "anticipation_max_m_s2": 1.0}"#;
    let (start, _) = meeting(weak, 8.0);
    let (lat_weak, _) = meeting(weak, 3.0);
    let (lat_ant, closest_ant) = meeting(anticipating, 3.0);
    println!(
        "lateral at 8 m {start:.3}; at 3 m: {lat_weak:.3} → {lat_ant:.3} m; closest {closest_ant:.3} m"
    );
    assert!((lat_weak - start).abs() < 0.005, "{start} → {lat_weak}");
    assert!(lat_ant > lat_weak + 0.03, "{lat_weak} vs {lat_ant}");
    // They pass without touching (two bodies of radius 0.2 m).
    assert!(closest_ant > 0.4, "{closest_ant}");
}

#[test]
fn anticipation_leaves_side_by_side_walkers_alone() {
    // Two walkers of the same flow abreast, 0.7 m apart, same speed: no collision ahead, so
    // anticipation adds nothing and the run is the same as without it.
    let pair = |social_force: &str| {
        let text = street(
            "abreast",
            3,
            [
                ([0.5, 3.6, 0.6, 3.65], [29.0, 3.0, 30.0, 4.3]),
                ([0.5, 4.3, 0.6, 4.35], [29.0, 3.7, 30.0, 5.0]),
            ],
            social_force,
            20.0,
        );
        recorded("abreast.json", &text).rows
    };
    let plain = pair(r#"{"ped_v0_m2_s2": 0.25}"#);
    let ant = pair(r#"{"ped_v0_m2_s2": 0.25, "anticipation_k_m2_s2": 0.5}"#);
    assert_eq!(plain.len(), ant.len());
    for (a, b) in plain.iter().zip(&ant) {
        assert!(
            (a.x - b.x).abs() < 1e-9 && (a.y - b.y).abs() < 1e-9,
            "{a:?} vs {b:?}"
        );
    }
}

/// The largest heading change over one recorded step (degrees) of any walker of `rec`.
fn max_turn_deg(rec: &Recording) -> f64 {
    let mut worst: f64 = 0.0;
    for track in rec.tracks().values() {
        let steps: Vec<[f64; 2]> = track
            .windows(2)
            .map(|w| [w[1].1[0] - w[0].1[0], w[1].1[1] - w[0].1[1]])
            .collect();
        for d in steps.windows(2) {
            worst = worst.max(turn_angle_deg(d[0], d[1]));
        }
    }
    worst
}

#[test]
fn strangers_passing_close_swerve_less_with_the_calibrated_avoidance() {
    // Two strangers on opposite lanes 0.45 m apart (centre to centre; bodies of 0.2 m): they
    // pass without touching if they walk straight. The elliptical repulsion at V0 0.25 m²/s²
    // (the calibrated candidate until 2026-12-22) swerves them at the last moment, which is
    // where the calibrated univ and zara2 turned 1° per step more than real walkers within
    // 0.5 m; the candidate the calibration uses now (V0 0.1) swerves them less.
    let passing = |social_force: &str| {
        let text = street(
            "passing",
            1,
            [
                ([0.5, 3.775, 0.6, 3.78], [29.0, 0.0, 30.0, 8.0]),
                ([29.4, 4.225, 29.5, 4.23], [0.0, 0.0, 1.0, 8.0]),
            ],
            social_force,
            30.0,
        );
        max_turn_deg(&recorded("passing.json", &text))
    };
    let calibrated = crowdbench::calibrate::avoidance::Avoidance::Anticipation.social_force();
    let before = crowdbench::scenario::spec::SocialForceSpec {
        ped_v0_m2_s2: Some(0.25),
        ..calibrated.clone()
    };
    let json = |f: &crowdbench::scenario::spec::SocialForceSpec| serde_json::to_string(f).unwrap();
    let (old, new) = (passing(&json(&before)), passing(&json(&calibrated)));
    println!("largest turn per step: V0 0.25 {old:.2}°, calibrated {new:.2}°");
    assert!(new < old, "{new} vs {old}");
}
