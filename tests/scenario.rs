//! Scenario files: parsing, validation (every problem at once), the committed JSON Schema, and
//! `bench validate`.

use std::path::{Path, PathBuf};
use std::process::Command;

use crowdbench::scenario::{ScenarioError, load_scenario, parse_scenario, schema_json};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn parse(text: &str) -> Result<crowdbench::scenario::Scenario, ScenarioError> {
    parse_scenario(Path::new("t.json"), text.as_bytes())
}

const MINIMAL: &str = r#"{
  "name": "mini", "seed": 3,
  "bounds": {"min": [0, 0], "max": [10, 6]},
  "flows": [{"origin": {"rect": [0, 0, 1, 6]}, "destination": {"rect": [9, 0, 10, 6]}, "rate_per_min": 30}]
}"#;

#[test]
fn schema_does_not_drift() {
    // Regenerate with: UPDATE_SCHEMA=1 cargo test --release schema_does_not_drift
    let path = root().join("scenarios/scenario.schema.json");
    let fresh = schema_json();
    if std::env::var_os("UPDATE_SCHEMA").is_some() {
        std::fs::write(&path, &fresh).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap();
    assert!(
        committed == fresh,
        "scenarios/scenario.schema.json is out of date; regenerate with UPDATE_SCHEMA=1 cargo test --release schema_does_not_drift"
    );
}

#[test]
fn defaults_are_helbing_molnar() {
    let s = parse(MINIMAL).unwrap();
    let f = s.social_force;
    assert_eq!(
        (f.tau_s, f.v_max_factor, f.ped_v0_m2_s2, f.ped_sigma_m),
        (0.5, 1.3, 2.1, 0.3)
    );
    assert_eq!(
        (
            f.obstacle_u0_m2_s2,
            f.obstacle_r_m,
            f.fov_deg,
            f.fov_outside_weight
        ),
        (10.0, 0.2, 200.0, 0.5)
    );
    assert_eq!(
        (s.flows[0].speed_mean_m_s, s.flows[0].speed_std_m_s),
        (1.34, 0.26)
    );
    assert_eq!(
        (
            s.timing.dt_s,
            s.timing.record_step_s,
            s.timing.steps_per_record
        ),
        (0.04, 0.4, 10)
    );
    assert_eq!((s.split.train, s.split.val, s.split.test), (0.7, 0.1, 0.2));
    assert_eq!((s.protocol.obs, s.protocol.pred), (8, 12));
}

#[test]
fn unknown_field_gives_line_and_column() {
    // A later stage's section (`training`) is not part of the format yet.
    let text = "{\n  \"name\": \"x\",\n  \"seed\": 1,\n  \"trainng\": {}\n}";
    match parse(text) {
        Err(ScenarioError::Parse {
            line,
            column,
            message,
            ..
        }) => {
            assert_eq!(line, 4, "{message}");
            assert!(column > 0);
            assert!(message.contains("unknown field `trainng`"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = r#"{
      "name": "Bad Name", "seed": 1,
      "bounds": {"min": [0, 0], "max": [10, 6]},
      "real": "hotle",
      "obstacles": [
        {"kind": "lamp_post", "center": [5, 3], "radius_m": 0},
        {"kind": "bench", "center": [2, 2], "size_m": [-1, 0.5]},
        {"kind": "building", "points": [[0, 0], [1, 1]]},
        {"kind": "shop_entrance", "label": "shop", "points": [[0, 6], [1, 6]], "door_at_m": 0.5, "door_width_m": 2}
      ],
      "flows": [{"origin": {"rect": [-5, 0, 1, 6]}, "destination": {"rect": [9, 0, 8, 6]}, "rate_per_min": -1}],
      "simulation": {"dt_s": 0.03},
      "split": {"train": 0.8, "val": 0.1, "test": 0.2}
    }"#;
    let Err(ScenarioError::Invalid(e)) = parse(text) else {
        panic!("expected validation problems")
    };
    let ats: Vec<&str> = e.problems.iter().map(|p| p.at.as_str()).collect();
    for want in [
        "name",
        "real",
        "obstacles[0].radius_m",
        "obstacles[1].size_m[0]",
        "obstacles[2].points",
        "obstacles[3].door_width_m",
        "flows[0].origin.rect",
        "flows[0].destination.rect",
        "flows[0].rate_per_min",
        "simulation.record_step_s",
        "split",
    ] {
        assert!(ats.contains(&want), "missing {want} in {ats:?}");
    }
    let msg = e.to_string();
    assert!(msg.contains("t.json"), "{msg}");
    assert!(
        msg.contains("found 0, expected a radius in metres (> 0)"),
        "{msg}"
    );
}

#[test]
fn stop_fields_are_validated_all_at_once() {
    // Old scenarios (no dwell, no pauses) stay valid and never stop.
    let s = parse(MINIMAL).unwrap();
    assert!(s.flows[0].dwell.is_none() && s.flows[0].pauses.is_none());
    assert_eq!(
        (s.social_force.hold_slack_m, s.social_force.hold_push_m_s2),
        (0.3, 1.5)
    );
    let text = r#"{
      "name": "stops", "seed": 1,
      "bounds": {"min": [0, 0], "max": [10, 6]},
      "obstacles": [{"kind": "bench", "center": [5, 3], "size_m": [3, 2]}],
      "flows": [{"origin": {"rect": [0, 0, 1, 6]}, "destination": {"rect": [9, 0, 10, 6]}, "rate_per_min": 5,
                 "dwell": {"fraction": 1.5, "spots": [[20, 3], [5, 3]], "spread_m": 0.3, "duration_s": [10, 5]},
                 "pauses": {"rate_per_min": -1, "duration_s": [0, 3]}},
                {"origin": {"rect": [0, 0, 1, 6]}, "destination": {"rect": [9, 0, 10, 6]}, "rate_per_min": 5,
                 "dwell": {"fraction": 0.5, "spots": [], "duration_s": [1, 2]}}],
      "social_force": {"hold_slack_m": -0.1, "hold_push_m_s2": 1e9}
    }"#;
    let Err(ScenarioError::Invalid(e)) = parse(text) else {
        panic!("expected validation problems")
    };
    let ats: Vec<&str> = e.problems.iter().map(|p| p.at.as_str()).collect();
    for want in [
        "flows[0].dwell.fraction",
        "flows[0].dwell.duration_s",
        "flows[0].dwell.spots[0]",
        "flows[0].pauses.rate_per_min",
        "flows[0].pauses.duration_s",
        "flows[1].dwell.spots",
        "social_force.hold_slack_m",
        "social_force.hold_push_m_s2",
    ] {
        assert!(ats.contains(&want), "missing {want} in {ats:?}");
    }
    let msg = e.to_string();
    assert!(
        msg.contains("flows[0].dwell.duration_s: found [10, 5], expected [min, max] in seconds"),
        "{msg}"
    );
    // A spot whose square lies on the bench has no room (checked once the rest is valid).
    let text = MINIMAL.replace(
        r#""rate_per_min": 30}"#,
        r#""rate_per_min": 30, "dwell": {"fraction": 0.5, "spots": [[5, 3]], "spread_m": 0.3, "duration_s": [5, 10]}}"#,
    ).replace(
        r#""flows""#,
        r#""obstacles": [{"kind": "bench", "center": [5, 3], "size_m": [3, 2]}], "flows""#,
    );
    let Err(ScenarioError::Invalid(e)) = parse(&text) else {
        panic!("expected the spot refused: {text}")
    };
    assert_eq!(e.problems.len(), 1, "{e}");
    assert_eq!(e.problems[0].at, "flows[0].dwell.spots[0].rect", "{e}");
    // And a valid one is kept.
    let ok = MINIMAL.replace(
        r#""rate_per_min": 30}"#,
        r#""rate_per_min": 30, "dwell": {"fraction": 0.5, "spots": [[5, 3]], "duration_s": [5, 10]}, "pauses": {"rate_per_min": 1, "duration_s": [1, 4]}}"#,
    );
    let s = parse(&ok).unwrap();
    let d = s.flows[0].dwell.as_ref().unwrap();
    assert_eq!(
        (d.fraction, d.min_s, d.max_s, d.spots.len()),
        (0.5, 5.0, 10.0, 1)
    );
    assert_eq!(d.spots[0].min, [4.25, 2.25]);
    assert_eq!(s.flows[0].pauses.unwrap().rate_per_min, 1.0);
}

#[test]
fn regions_outside_bounds_or_inside_obstacles_are_errors() {
    let text = r#"{
      "name": "r", "seed": 1,
      "bounds": {"min": [0, 0], "max": [10, 6]},
      "obstacles": [{"kind": "building", "points": [[8, 0], [10, 0], [10, 6], [8, 6]]}],
      "flows": [
        {"origin": {"rect": [-1, 0, 1, 6]}, "destination": {"rect": [8.5, 1, 9.5, 5]}, "rate_per_min": 10},
        {"origin": {"rect": [0, 0, 1, 6]}, "destination": {"door": "nowhere"}, "rate_per_min": 10}
      ]
    }"#;
    let Err(ScenarioError::Invalid(e)) = parse(text) else {
        panic!("expected validation problems")
    };
    let got: Vec<(String, String)> = e
        .problems
        .iter()
        .map(|p| (p.at.clone(), p.expected.clone()))
        .collect();
    assert!(
        got.iter()
            .any(|(a, x)| a == "flows[0].origin.rect" && x.contains("inside the bounds")),
        "{got:?}"
    );
    assert!(
        got.iter()
            .any(|(a, x)| a == "flows[0].destination.rect" && x.contains("inside or on obstacles")),
        "{got:?}"
    );
    assert!(
        got.iter()
            .any(|(a, x)| a == "flows[1].destination.door" && x.contains("shop_entrance")),
        "{got:?}"
    );
}

#[test]
fn shipped_scenarios_are_valid() {
    let mut files = Vec::new();
    for dir in ["scenarios", "scenarios/stress"] {
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "json")
                && !p.to_string_lossy().ends_with(".schema.json")
            {
                files.push(p);
            }
        }
    }
    assert!(files.len() >= 7, "{files:?}");
    for f in files {
        let s = load_scenario(&f).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            f.file_stem().unwrap().to_string_lossy(),
            s.name,
            "scenario name matches its file"
        );
    }
}

fn bench() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bench"))
}

#[test]
fn cli_validate_typo_exits_2_with_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("typo.json");
    std::fs::write(&f, MINIMAL.replace("\"seed\"", "\"sed\"")).unwrap();
    let out = bench().arg("validate").arg(&f).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("typo.json: line 2, column"), "{err}");
    assert!(err.contains("unknown field `sed`"), "{err}");
}

#[test]
fn cli_validate_ok_and_simulate_bad_input_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("mini.json");
    std::fs::write(&good, MINIMAL).unwrap();
    let out = bench().arg("validate").arg(&good).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bad = dir.path().join("bad.json");
    std::fs::write(
        &bad,
        MINIMAL.replace("\"rate_per_min\": 30", "\"rate_per_min\": -30"),
    )
    .unwrap();
    let ds = dir.path().join("out");
    let out = bench()
        .arg("simulate")
        .arg(&bad)
        .arg("--out")
        .arg(&ds)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("flows[0].rate_per_min: found -30"), "{err}");
    assert!(!ds.exists());
    // An occupied directory that is not a dataset is refused before anything runs, and kept.
    let occupied = dir.path().join("notes");
    std::fs::create_dir(&occupied).unwrap();
    std::fs::write(occupied.join("keep.txt"), "mine").unwrap();
    let out = bench()
        .arg("simulate")
        .arg(&good)
        .arg("--out")
        .arg(&occupied)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(occupied.join("keep.txt")).unwrap(),
        "mine"
    );
    // A fresh directory gets a dataset, and a second run replaces it.
    let fresh = dir.path().join("mini_ds");
    for _ in 0..2 {
        let out = bench()
            .arg("simulate")
            .arg(&good)
            .arg("--out")
            .arg(&fresh)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(fresh.join("dataset.json").is_file());
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(
        leftovers.is_empty(),
        "temporary directories left: {leftovers:?}"
    );
}

/// The README's command, `bench validate scenarios/*.json scenarios/stress/*.json`, as the shell
/// expands it: the committed schema matches the glob and is skipped, every scenario is ok.
#[test]
fn readme_validate_glob_passes() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<std::path::PathBuf> = Vec::new();
    for dir in ["scenarios", "scenarios/stress"] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "json") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.iter().any(|f| f.ends_with("scenario.schema.json")));
    let out = bench().arg("validate").args(&files).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("scenario.schema.json: skipped"), "{stdout}");
}

/// `wander_turns` without a spread would silently do nothing: it is refused, naming the field.
#[test]
fn wander_turns_without_a_spread_is_refused() {
    let text = r#"{"name": "t", "seed": 1, "bounds": {"min": [0, 0], "max": [20, 10]},
        "flows": [{"origin": {"rect": [0.5, 2, 1.5, 8]}, "destination": {"rect": [18.5, 2, 19.5, 8]}, "rate_per_min": 6}],
        "social_force": {"wander_turns": true}}"#;
    let err = crowdbench::scenario::parse_scenario(std::path::Path::new("t.json"), text.as_bytes())
        .expect_err("refused");
    let msg = err.to_string();
    assert!(
        msg.contains("social_force.wander_turns") && msg.contains("wander_deg > 0"),
        "{msg}"
    );
}
