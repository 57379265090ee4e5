//! `bench train --augment`: a synthetic dataset's train part added to a split's training
//! recordings, recorded in the run, and refused where it would leak the held-out scene.

use std::path::Path;

use crate::util::{bench, root, stderr, stdout};

/// The shipped wall-and-door training scene, shortened to two minutes, simulated into `dir`.
fn short_street_doors(dir: &Path) -> String {
    let text = std::fs::read_to_string(root().join("scenarios/augment/street_doors.json")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    doc.as_object_mut().unwrap().remove("$schema");
    doc["simulation"]["duration_s"] = serde_json::json!(120.0);
    doc["simulation"]["warmup_s"] = serde_json::json!(20.0);
    let scenario = dir.join("street_doors.json");
    std::fs::write(&scenario, doc.to_string()).unwrap();
    let out = dir.join("street_doors");
    let (scenario, out_s) = (scenario.display().to_string(), out.display().to_string());
    let o = bench(&root(), &["simulate", &scenario, "--out", &out_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    out_s
}

/// `bench train --scene hotel --model hho --preset quick` with `extra` arguments.
fn train_hotel_quick(extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "train", "--scene", "hotel", "--model", "hho", "--preset", "quick",
    ];
    args.extend_from_slice(extra);
    bench(&root(), &args)
}

fn run_json(run: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap()
}

#[test]
fn an_augmented_run_trains_on_more_windows_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let synthetic = short_street_doors(dir.path());
    let train = |out: &Path, extra: &[&str]| {
        let out_s = out.display().to_string();
        let o = train_hotel_quick(&[&["--out", out_s.as_str()], extra].concat());
        assert!(o.status.success(), "{}", stderr(&o));
    };
    let (plain, with) = (dir.path().join("plain"), dir.path().join("with"));
    train(&plain, &[]);
    train(&with, &["--augment", &synthetic]);
    let (a, b) = (run_json(&plain), run_json(&with));
    assert!(a.get("augment").is_none(), "{a}");
    assert_eq!(b["augment"], serde_json::json!(["street_doors"]));
    // The added recordings are part of the run's identity; the split is still the hotel one.
    assert_ne!(a["data_digest"], b["data_digest"]);
    assert_eq!(
        (b["dataset"].as_str(), b["scene"].as_str()),
        (Some("eth_ucy"), Some("hotel"))
    );
    let with_s = with.display().to_string();
    // Resuming it without the same added data is refused, naming what differs.
    let o = train_hotel_quick(&["--out", &with_s, "--resume"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("added training data"), "{}", stderr(&o));
    let o = bench(&root(), &["eval", "--checkpoint", &with_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o)
            .contains("trained on the hotel split of eth_ucy and the train parts of street_doors"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn a_crowd_fitted_to_the_held_out_scene_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // A card whose scene says it mirrors the real hotel (as `bench calibrate --scene hotel`'s
    // crowds do): its data must not train the run held out for hotel.
    card(
        dir.path(),
        "hotel_copy",
        &["hotel_copy"],
        0.4,
        "",
        Some("hotel"),
    );
    let ds = dir.path().display().to_string();
    let o = train_hotel_quick(&["--augment", &ds]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("crowd fitted to the real `hotel`") && e.contains(&ds),
        "{e}"
    );
    // Nothing was written.
    assert!(
        !root()
            .join("runs/eth_ucy/hotel/hho_quick_with_hotel_copy")
            .exists()
    );
}

/// A dataset card in `dir` named `name` with `scenes` scenes of one recording each, recorded
/// every `dt_s`, whose train parts hold `train` (the same text in each), and whose scenes say
/// they were fitted to the real scene `real`, if given.
fn card(dir: &Path, name: &str, scenes: &[&str], dt_s: f64, train: &str, real: Option<&str>) {
    let real = real.map_or(String::new(), |r| format!(r#", "real": "{r}""#));
    let mut scene_cards = Vec::new();
    for s in scenes {
        std::fs::create_dir_all(dir.join(format!("splits/{s}/train"))).unwrap();
        std::fs::write(dir.join(format!("splits/{s}/train/rec_{s}.txt")), train).unwrap();
        scene_cards.push(format!(
            r#""{s}": {{"camera": "c", "test": ["rec_{s}"]{real}}}"#
        ));
    }
    std::fs::create_dir_all(dir.join("obstacles")).unwrap();
    std::fs::write(dir.join("obstacles/c.json"), r#"{"obstacles": []}"#).unwrap();
    let recordings: Vec<String> = scenes
        .iter()
        .map(|s| format!(r#""rec_{s}": {{"camera": "c"}}"#))
        .collect();
    std::fs::write(
        dir.join("dataset.json"),
        format!(
            r#"{{"name": "{name}",
            "format": {{"columns": "frame_id ped_id x y", "separator": "tab", "frame_step": 10, "dt_s": {dt_s}, "units": "metres"}},
            "scenes": {{{}}}, "cameras": {{"c": {{"obstacles": "obstacles/c.json"}}}},
            "recordings": {{{}}}}}"#,
            scene_cards.join(", "),
            recordings.join(", ")
        ),
    )
    .unwrap();
}

#[test]
fn what_would_leak_the_held_out_scene_or_mix_time_scales_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let walk: String = (0..30)
        .map(|t| format!("{}\t1\t{}\t0.0\n", t * 10, t as f64 * 0.5))
        .collect();
    let make = |sub: &str, name: &str, scenes: &[&str], dt: f64, train: &str| {
        let d = dir.path().join(sub);
        card(&d, name, scenes, dt, train, None);
        d.display().to_string()
    };
    let two_scenes = make("two", "two_scenes", &["a", "b"], 0.4, &walk);
    let fast = make("fast", "fast", &["a"], 0.2, &walk);
    // A renamed copy of one of the hotel split's own train recordings.
    let real = std::fs::read_to_string(
        root().join("datasets/eth_ucy/splits/hotel/train/biwi_eth_train.txt"),
    )
    .unwrap();
    let copy = make("copy", "renamed_copy", &["a"], 0.4, &real);
    let fine = make("fine", "fine", &["a"], 0.4, &walk);
    let eth_ucy = root().join("datasets/eth_ucy").display().to_string();
    let refused = |extra: &[&str], expect: &str| {
        let o = train_hotel_quick(extra);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("--augment ") && e.contains(expect),
            "{extra:?}: {e}"
        );
    };
    // The dataset trained on, given by its path.
    refused(
        &["--augment", &eth_ucy],
        "found the dataset trained on (eth_ucy)",
    );
    refused(
        &["--augment", &fine, "--augment", &fine],
        "`fine` is given twice",
    );
    refused(
        &["--augment", &two_scenes],
        "has 2 scenes (a, b); expected a dataset of one scene",
    );
    refused(&["--augment", &fast], "recorded every 0.2 s");
    refused(&["--augment", &copy], "has the same bytes");
    refused(&["--augment", "no_such_dataset"], "no_such_dataset");
}

#[test]
fn a_table_adds_each_crowd_to_every_split_but_the_one_it_mirrors() {
    let dir = tempfile::tempdir().unwrap();
    let walk = |y: f64| -> String {
        (0..30)
            .map(|t| format!("{}\t1\t{}\t{y}\n", t * 10, t as f64 * 0.5))
            .collect()
    };
    let (mirror, other) = (dir.path().join("mirror"), dir.path().join("other"));
    // One crowd fitted to hotel (its card's `real`), one fitted to no scene.
    card(
        &mirror,
        "hotel_mirror",
        &["m"],
        0.4,
        &walk(1.0),
        Some("hotel"),
    );
    card(&other, "other_crowd", &["o"], 0.4, &walk(2.0), None);
    let (runs, out) = (dir.path().join("runs"), dir.path().join("table"));
    let s = |p: &Path| p.display().to_string();
    let args = [
        "table",
        "--dataset",
        "eth_ucy",
        "--models",
        "hh,cvm",
        "--scenes",
        "eth,hotel",
        "--preset",
        "quick",
        "--runs",
        &s(&runs),
        "--out",
        &s(&out),
        "--augment",
        &s(&mirror),
        "--augment",
        &s(&other),
    ];
    let o = bench(&root(), &args);
    assert!(o.status.success(), "{}", stderr(&o));
    // eth's runs get both crowds, hotel's only the one not fitted to hotel.
    let eth = runs.join("eth_ucy/eth/hh_quick_with_hotel_mirror+other_crowd");
    let hotel = runs.join("eth_ucy/hotel/hh_quick_with_other_crowd");
    assert_eq!(
        run_json(&eth)["augment"],
        serde_json::json!(["hotel_mirror", "other_crowd"])
    );
    assert_eq!(
        run_json(&hotel)["augment"],
        serde_json::json!(["other_crowd"])
    );
    let table = |o: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(o.join("table.json")).unwrap()).unwrap()
    };
    let first = table(&out);
    assert_eq!(
        first["augment"],
        serde_json::json!({"eth": ["hotel_mirror", "other_crowd"], "hotel": ["other_crowd"]})
    );
    let md = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(md.contains("- hotel: other_crowd\n"), "{md}");
    // Run again, the runs are found where the first run put them, and the rows are the same.
    let again = dir.path().join("again");
    let mut args2 = args.to_vec();
    let again_s = s(&again);
    args2[12] = &again_s;
    let o = bench(&root(), &args2);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("reused") && !stderr(&o).contains(": trained"),
        "{}",
        stderr(&o)
    );
    assert_eq!(table(&again)["rows"], first["rows"]);
}
