//! Scenarios that are valid field by field but cannot run here, or that mean nothing: each is
//! refused by `bench validate` with exit 2, the field and the limit named (issue 12, items 5, 6,
//! 9 and 10). Each case is named after what happened before its fix.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::util::{root, stderr, stdout};

fn hotel_like() -> Value {
    serde_json::from_str(
        &std::fs::read_to_string(root().join("scenarios/hotel_like.json")).unwrap(),
    )
    .unwrap()
}

/// `bench validate` on `v` (plus `extra` flags), killed after 60 s: (exit code, stdout, stderr).
fn validate(v: &Value, extra: &[&str]) -> (Option<i32>, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("s.json");
    std::fs::write(&f, serde_json::to_string_pretty(v).unwrap()).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_bench"))
        .arg("validate")
        .arg(&f)
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("bench validate still running after 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    (o.status.code(), stdout(&o), stderr(&o))
}

fn refused(v: &Value, needles: &[&str]) {
    let (code, _, e) = validate(v, &[]);
    assert_eq!(code, Some(2), "{e}");
    for n in needles {
        assert!(e.contains(n), "{n:?} not in:\n{e}");
    }
}

#[test]
fn a_standing_group_of_four_billion_no_longer_hangs_validate() {
    let mut v = hotel_like();
    v["standing_groups"] = json!([{"center": [0.0, 0.0], "count": 4_294_967_295u32}]);
    refused(&v, &["standing_groups[0].spread_m", "4294967295 people"]);
}

#[test]
fn bounds_of_1e300_are_refused_not_a_panic() {
    let mut v = hotel_like();
    v["bounds"] = json!({"min": [-1e300, -1e300], "max": [1e300, 1e300]});
    refused(&v, &["bounds", "within 100000 m of the origin"]);
}

#[test]
fn a_scene_shifted_to_1e7_m_is_refused_not_frozen() {
    let mut v = hotel_like();
    v["bounds"] = json!({"min": [1e7, 1e7], "max": [1e7 + 8.0, 1e7 + 15.0]});
    refused(&v, &["bounds", "within 100000 m"]);
}

#[test]
fn a_20_km_scene_is_refused_unless_the_user_means_it() {
    // Before: a 9.6 GB allocation and SIGABRT in the simulator's setup.
    let mut v = hotel_like();
    v["bounds"] = json!({"min": [-10000.0, -10000.0], "max": [10000.0, 10000.0]});
    v["flows"] = json!([{
        "origin": {"rect": [-10.0, -10.0, -9.0, -9.0]},
        "destination": {"rect": [9.0, 9.0, 10.0, 10.0]},
        "rate_per_min": 10
    }]);
    v["obstacles"] = json!([]);
    refused(&v, &["bounds", "blocks of 1 m²", "--allow-large"]);
    let (code, out, e) = validate(&v, &["--allow-large"]);
    assert_eq!(code, Some(0), "{e}");
    assert!(out.contains("MB"), "the estimate is printed: {out}");
}

#[test]
fn step_counts_crowds_and_agent_steps_have_limits() {
    // dt_s 1e-9: 3e11 steps.
    let mut v = hotel_like();
    v["simulation"]["dt_s"] = json!(1e-9);
    v["simulation"]["record_step_s"] = json!(0.4);
    refused(&v, &["simulation.dt_s", "simulation steps"]);
    // A million initial walkers: hours of O(N²) placement.
    let mut v = hotel_like();
    v["flows"][0]["initial_count"] = json!(1_000_000);
    refused(&v, &["people placed at t = 0"]);
    // 6000 arrivals a minute on every flow for ten hours (hotel_like's flows are walks of a
    // few seconds each).
    let mut v = hotel_like();
    for f in v["flows"].as_array_mut().unwrap() {
        f["rate_per_min"] = json!(6000);
    }
    v["simulation"]["duration_s"] = json!(36000);
    refused(&v, &["agent-steps"]);
}

#[test]
fn forces_that_freeze_the_crowd_are_refused() {
    let mut v = hotel_like();
    v["social_force"] = json!({"tau_s": 1e-300, "ped_v0_m2_s2": 1e300});
    refused(
        &v,
        &[
            "social_force.tau_s",
            "0.05 ≤ τ ≤ 10",
            "social_force.ped_v0_m2_s2",
        ],
    );
}

#[test]
fn null_is_not_a_default_and_the_protocol_is_the_one_eval_uses() {
    // Before: `"duration_s": null` silently meant 300 s, and a protocol of obs 6 was written to
    // the card and then ignored by train and eval.
    let mut v = hotel_like();
    v["simulation"]["duration_s"] = Value::Null;
    v["protocol"] = json!({"obs": 6});
    refused(
        &v,
        &["simulation.duration_s: found null", "protocol.obs: found 6"],
    );
}

#[test]
fn shipped_scenarios_are_within_the_limits_and_print_their_estimate() {
    let (code, out, e) = validate(&hotel_like(), &[]);
    assert_eq!(code, Some(0), "{e}");
    assert!(out.contains("agent-steps"), "{out}");
}

#[test]
fn a_run_that_put_bodies_inside_obstacles_is_a_failure() {
    use crowdbench::sim::{RunStats, SpeedStats, implausible};
    let speed = SpeedStats {
        samples: 10,
        mean_m_s: Some(1.2),
        std_m_s: Some(0.1),
        percentiles_m_s: vec![],
        histogram_0p2_m_s: vec![],
    };
    let ok = RunStats {
        spawned: 5,
        ..RunStats::default()
    };
    assert_eq!(implausible(&ok, &speed, true), None);
    let inside = RunStats {
        obstacle_penetrations: 249,
        ..ok.clone()
    };
    let why = implausible(&inside, &speed, true).expect("penetrations");
    assert!(why.contains("249 agent-steps inside an obstacle"), "{why}");
    let frozen = SpeedStats {
        mean_m_s: Some(0.001),
        ..speed.clone()
    };
    assert!(
        implausible(&ok, &frozen, true)
            .expect("frozen")
            .contains("froze")
    );
    assert_eq!(
        implausible(&ok, &frozen, false),
        None,
        "standing groups only"
    );
}
