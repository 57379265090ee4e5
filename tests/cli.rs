//! The `bench` command line as a user runs it.

use std::path::Path;

use crate::util::{bench, root, stderr, stdout};

#[test]
fn help_lists_the_commands() {
    let o = bench(&root(), &["--help"]);
    assert!(o.status.success());
    let s = stdout(&o);
    assert!(s.contains("eval") && s.contains("obstacles"), "{s}");
}

#[test]
fn unknown_model_is_usage_error() {
    let o = bench(&root(), &["eval", "--model", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nope"));
}

#[test]
fn missing_dataset_exits_2_and_names_the_paths() {
    let o = bench(
        &root(),
        &["eval", "--dataset", "no_such_dataset", "--model", "cvm"],
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("no_such_dataset/dataset.json"), "{e}");
}

#[test]
fn unknown_scene_exits_2_and_lists_scenes() {
    let o = bench(&root(), &["eval", "--model", "cvm", "--scene", "paris"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("no scene `paris`") && e.contains("hotel"), "{e}");
}

/// A small dataset directory: the card, one scene with one test file, one obstacle file.
fn tiny_dataset(dir: &Path, trajectories: &str) {
    std::fs::create_dir_all(dir.join("splits/s/test")).unwrap();
    std::fs::create_dir_all(dir.join("obstacles")).unwrap();
    std::fs::write(
        dir.join("dataset.json"),
        r#"{"name": "tiny",
            "format": {"columns": "frame_id ped_id x y", "separator": "tab", "frame_step": 10, "dt_s": 0.4, "units": "metres"},
            "scenes": {"s": {"camera": "c", "test": ["rec"]}},
            "cameras": {"c": {"obstacles": "obstacles/c.json"}},
            "recordings": {"rec": {"camera": "c"}}}"#,
    )
    .unwrap();
    std::fs::write(
        dir.join("obstacles/c.json"),
        r#"{"obstacles": [{"kind": "lamp_post", "center": [50, 50], "radius_m": 0.15}]}"#,
    )
    .unwrap();
    std::fs::write(dir.join("splits/s/test/rec.txt"), trajectories).unwrap();
}

fn two_walkers() -> String {
    let mut s = String::new();
    for t in 0..21 {
        s += &format!("{}\t1\t{}\t0.0\n", t * 10, t as f64 * 0.5);
        s += &format!("{}\t2.0\t{}\t5.0\n", t * 10, 10.0 - t as f64 * 0.4);
    }
    s
}

#[test]
fn eval_on_a_dataset_directory_writes_json() {
    let dir = tempfile::tempdir().unwrap();
    tiny_dataset(dir.path(), &two_walkers());
    let json = dir.path().join("out/result.json");
    let o = bench(
        dir.path(),
        &[
            "eval",
            "--dataset",
            ".",
            "--model",
            "cvm",
            "--json",
            json.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["crowdbench_version"], "0.1.0");
    assert_eq!(v["protocol"]["window_rule"], "sgan");
    assert_eq!(v["protocol"]["best_of_rule"], "per_agent");
    assert_eq!(v["protocol"]["obstacle_collision"]["body_radius_m"], 0.2);
    let row = &v["rows"][0];
    // 21 frames: windows starting at frames 0 and 10, both walkers counted in each.
    assert_eq!(row["windows"], 2);
    assert_eq!(row["agents"], 4);
    let ade = row["ade_m"].as_f64().unwrap();
    assert!(
        ade.abs() < 1e-9,
        "straight lines at constant speed: CVM is exact, got {ade}"
    );
    assert!(row["min_ade_m"].is_null() && row["k"].is_null());
    // A single scene: no average row.
    assert_eq!(v["rows"].as_array().unwrap().len(), 1);
}

#[test]
fn eval_output_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.json");
    let b = dir.path().join("b.json");
    for p in [&a, &b] {
        let o = bench(
            &root(),
            &[
                "eval",
                "--model",
                "linear",
                "--scene",
                "hotel",
                "--json",
                p.to_str().unwrap(),
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn corrupt_trajectory_file_exits_2_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = two_walkers();
    text += "210\t1\t1.0\tnan\n";
    tiny_dataset(dir.path(), &text);
    let json = dir.path().join("never.json");
    let o = bench(
        dir.path(),
        &[
            "eval",
            "--dataset",
            ".",
            "--model",
            "cvm",
            "--json",
            json.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("rec.txt:43:") && e.contains("not finite"), "{e}");
    assert!(!json.exists(), "nothing written on bad input");
}

#[test]
fn bad_obstacle_file_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    tiny_dataset(dir.path(), &two_walkers());
    std::fs::write(
        dir.path().join("obstacles/c.json"),
        r#"{"obstacles": [{"kind": "tree", "center": [1, 1], "radius_m": -1}]}"#,
    )
    .unwrap();
    let o = bench(dir.path(), &["eval", "--dataset", ".", "--model", "cvm"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("c.json") && e.contains("obstacles[0].radius_m: found -1"),
        "{e}"
    );
}

#[test]
fn predictions_are_trajnet_ndjson() {
    let dir = tempfile::tempdir().unwrap();
    tiny_dataset(dir.path(), &two_walkers());
    let o = bench(
        dir.path(),
        &[
            "eval",
            "--dataset",
            ".",
            "--model",
            "cvm",
            "--predictions",
            "pred",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let gt = std::fs::read_to_string(dir.path().join("pred/ground_truth/s/rec.ndjson")).unwrap();
    let pr = std::fs::read_to_string(dir.path().join("pred/cvm/s/rec.ndjson")).unwrap();
    let gt_rows: Vec<serde_json::Value> = gt
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let pr_rows: Vec<serde_json::Value> = pr
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // 4 scenes (2 windows × 2 agents), then all 42 observations.
    assert_eq!(
        gt_rows.iter().filter(|r| r.get("scene").is_some()).count(),
        4
    );
    assert_eq!(
        gt_rows.iter().filter(|r| r.get("track").is_some()).count(),
        42
    );
    assert_eq!(gt_rows[0]["scene"]["fps"], 2.5);
    // Each scene: 12 predicted rows for the primary and 12 for the other agent.
    let preds: Vec<&serde_json::Value> = pr_rows.iter().filter_map(|r| r.get("track")).collect();
    assert_eq!(preds.len(), 4 * 24);
    assert!(preds.iter().all(|t| t["prediction_number"] == 0));
    assert_eq!(preds[0]["scene_id"], 0);
    assert_eq!(preds[0]["f"], 80);
}

/// The README's main job: the five scenes and their average, with the reference counts.
#[test]
fn main_job_prints_five_scenes_and_average() {
    let o = bench(&root(), &["eval", "--dataset", "eth_ucy", "--model", "cvm"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    for (scene, windows, agents) in [
        ("eth", 70, 181),
        ("hotel", 301, 1053),
        ("univ", 947, 24334),
        ("zara1", 602, 2253),
        ("zara2", 921, 5833),
        ("average", 2841, 33654),
    ] {
        let line = s
            .lines()
            .find(|l| l.split_whitespace().nth(1) == Some(scene))
            .unwrap_or_else(|| panic!("no {scene} row in\n{s}"));
        let cells: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(cells[2], windows.to_string(), "{line}");
        assert_eq!(cells[3], agents.to_string(), "{line}");
    }
    assert!(s.contains("Trajnet++"), "the rules are printed: {s}");
}

/// The learned-model commands of the README at the `quick` preset, on hotel: `bench train`, then
/// `bench eval --checkpoint`, then `bench table` for all six models (training what is missing,
/// reusing what is there), twice: the second run trains nothing, computes no evaluation (the
/// cache holds them all) and writes the same table.
#[test]
fn train_eval_and_the_six_model_table_at_quick() {
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs");
    let run = runs.join("eth_ucy/hotel/hho_quick");
    let run_s = run.display().to_string();
    let o = bench(
        &root(),
        &[
            "train",
            "--dataset",
            "eth_ucy",
            "--scene",
            "hotel",
            "--model",
            "hho",
            "--preset",
            "quick",
            "--out",
            &run_s,
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(run.join("best/model.bpk").is_file() && run.join("loss_curve.csv").is_file());
    // The checkpoint alone: run.json names the model, the dataset and the scene.
    let o = bench(&root(), &["eval", "--checkpoint", &run_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.contains("hho (quick)") && s.contains("hotel split, test part (biwi_hotel)"),
        "{s}"
    );
    assert!(
        s.contains("paper ADE m") && s.contains("NLL"),
        "columns: {s}"
    );
    // Another scene of the dataset it was trained on would be scored on its training data.
    let o = bench(
        &root(),
        &["eval", "--checkpoint", &run_s, "--scene", "zara1"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("data it was trained on"),
        "{}",
        stderr(&o)
    );
    // A --model that is not the checkpoint's is refused.
    let o = bench(&root(), &["eval", "--checkpoint", &run_s, "--model", "hh"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // Another dataset: the transfer direction of `bench run`.
    let tiny = dir.path().join("tiny");
    tiny_dataset(&tiny, &two_walkers());
    let o = bench(
        &root(),
        &[
            "eval",
            "--checkpoint",
            &run_s,
            "--dataset",
            &tiny.display().to_string(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("tiny, s split, test part (rec)"),
        "{}",
        stdout(&o)
    );

    let out = dir.path().join("table");
    // `bench table` on the hotel split at quick, over `runs`, with `extra` arguments.
    let table_with = |out: &Path, extra: &[&str]| {
        let (runs, out) = (runs.display().to_string(), out.display().to_string());
        let mut args = vec![
            "table",
            "--dataset",
            "eth_ucy",
            "--scenes",
            "hotel",
            "--preset",
            "quick",
            "--runs",
            &runs,
            "--out",
            &out,
        ];
        args.extend_from_slice(extra);
        let o = bench(&root(), &args);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let table = |out: &Path| table_with(out, &[]);
    let first = table(&out);
    // hho was trained above and is reused; the other three learned models are trained here.
    let trained = |log: &str, m: &str| {
        log.lines()
            .any(|l| l.starts_with(&format!("{m} on eth_ucy/hotel: trained (")))
    };
    assert!(!trained(&first, "hho"), "{first}");
    for m in ["srnn", "social_attention", "hh"] {
        assert!(trained(&first, m), "{m} not trained:\n{first}");
    }
    let md = std::fs::read_to_string(out.join("table.md")).unwrap();
    for m in ["srnn", "social_attention", "hh", "hho", "cvm", "linear"] {
        assert!(
            md.contains(&format!("| {m} (quick) | ")),
            "{m} missing:\n{md}"
        );
    }
    assert!(md.contains("The paper's Table 1"), "{md}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("table.json")).unwrap()).unwrap();
    assert_eq!(doc["rows"].as_array().map(Vec::len), Some(6));
    let cached = |doc: &serde_json::Value| -> Vec<bool> {
        doc["timing"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t["eval_cached"].as_bool().unwrap())
            .collect()
    };
    assert_eq!(cached(&doc), vec![false; 6], "{first}");
    let again = dir.path().join("table2");
    let second = table(&again);
    for m in ["srnn", "social_attention", "hh", "hho"] {
        assert!(!trained(&second, m), "{m} trained again:\n{second}");
    }
    // Nothing left to do, and every evaluation is read back from the cache, to the same table.
    assert!(
        second.contains("(0 training runs and 0 of 6 evaluations to do;"),
        "{second}"
    );
    assert_eq!(second.matches("read from the cache").count(), 6, "{second}");
    let doc2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(again.join("table.json")).unwrap()).unwrap();
    assert_eq!(cached(&doc2), vec![true; 6], "{second}");
    assert_eq!(md, std::fs::read_to_string(again.join("table.md")).unwrap());

    // A seed ensemble of two: the seed-42 run above is its first member, the second is trained
    // at seed 43 beside it, and the pair is one row.
    let x2 = dir.path().join("table_x2");
    let log = table_with(&x2, &["--models", "hho,cvm", "--members", "2"]);
    assert!(log.contains("hho on eth_ucy/hotel: reused ("), "{log}");
    assert!(
        log.contains("hho on eth_ucy/hotel (seed 43): trained ("),
        "{log}"
    );
    let member = runs.join("eth_ucy/hotel/hho_quick_seed43");
    assert!(member.join("best/model.bpk").is_file());
    let md = std::fs::read_to_string(x2.join("table.md")).unwrap();
    assert!(md.contains("| hho_x2 (quick) | "), "{md}");
    let member_s = member.display().to_string();
    // Both name the members: table.md's runs section, table.json's timing (seeds, directories
    // and weights' SHA-256; a baseline's job lists none).
    assert!(
        md.contains(&format!(
            "| hho_x2 (quick) | hotel | 42, 43 | `{}`, `{member_s}` |",
            runs.join("eth_ucy/hotel/hho_quick").display()
        )),
        "{md}"
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(x2.join("table.json")).unwrap()).unwrap();
    let job = |m: &str| {
        doc["timing"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["model"] == m)
            .unwrap()
            .clone()
    };
    let refs = job("hho_x2")["checkpoints"].as_array().unwrap().clone();
    let seeds: Vec<u64> = refs.iter().map(|c| c["seed"].as_u64().unwrap()).collect();
    assert_eq!(seeds, vec![42, 43]);
    assert_eq!(refs[1]["dir"], member_s.as_str());
    assert!(
        refs.iter()
            .all(|c| c["weights_sha256"].as_str().unwrap().len() == 64)
    );
    assert!(job("cvm").get("checkpoints").is_none());
    let json = dir.path().join("x2_eval.json");
    let json_s = json.display().to_string();
    let o = bench(
        &root(),
        &[
            "eval",
            "--checkpoint",
            &run_s,
            "--checkpoint",
            &member_s,
            "--json",
            &json_s,
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("hho_x2 (seed ensemble of 2 checkpoints"),
        "{}",
        stdout(&o)
    );
    // The same members, and the same weights, as the table's.
    let eval: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(eval["checkpoints"], serde_json::Value::Array(refs));
    // The same run twice is not an ensemble.
    let o = bench(
        &root(),
        &["eval", "--checkpoint", &run_s, "--checkpoint", &run_s],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("seed 42 again"), "{}", stderr(&o));
}

#[test]
fn a_dataset_without_windows_says_why() {
    let dir = tempfile::tempdir().unwrap();
    // 10 frames: shorter than the 20 (8 + 12) one window needs.
    let mut s = String::new();
    for t in 0..10 {
        s += &format!(
            "{}\t1\t{}\t0.0\n{}\t2\t{}\t3.0\n",
            t * 10,
            t as f64 * 0.5,
            t * 10,
            t as f64 * 0.4
        );
    }
    tiny_dataset(dir.path(), &s);
    let o = bench(dir.path(), &["eval", "--dataset", ".", "--model", "cvm"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("warning:") && e.contains("no window") && e.contains("fewer than the 20"),
        "{e}"
    );
}

/// `bench train --edge-hidden/--node-hidden/--embed`: the sizes go into the run's config, the
/// checkpoint loads at them for evaluation, and a size of 0 is refused.
#[test]
fn train_takes_the_model_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("hh_sized");
    let run_s = run.display().to_string();
    let args = |edge: &'static str| {
        vec![
            "train",
            "--dataset",
            "eth_ucy",
            "--scene",
            "hotel",
            "--model",
            "hh",
            "--preset",
            "quick",
            "--epochs",
            "1",
            "--train-windows",
            "16",
            "--edge-hidden",
            edge,
            "--node-hidden",
            "10",
            "--embed",
            "6",
        ]
    };
    let mut a = args("12");
    a.extend(["--out", &run_s]);
    let o = bench(&root(), &a);
    assert!(o.status.success(), "{}", stderr(&o));
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    let f = &info["config"]["forecaster"];
    assert_eq!(
        (
            &f["edge_hidden"],
            &f["node_hidden"],
            &f["embed"],
            &f["attention"]
        ),
        (&12.into(), &10.into(), &6.into(), &6.into())
    );
    let o = bench(&root(), &["eval", "--checkpoint", &run_s]);
    assert!(o.status.success(), "{}", stderr(&o));

    let other = dir.path().join("zero").display().to_string();
    let mut a = args("0");
    a.extend(["--out", &other]);
    let o = bench(&root(), &a);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--edge-hidden: found 0, expected at least 1 unit"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("zero").exists());
}
