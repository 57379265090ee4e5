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

fn run_json(run: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap()
}

#[test]
fn an_augmented_run_trains_on_more_windows_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let synthetic = short_street_doors(dir.path());
    let train = |out: &Path, extra: &[&str]| {
        let out_s = out.display().to_string();
        let mut args = vec![
            "train", "--scene", "hotel", "--model", "hho", "--preset", "quick", "--out", &out_s,
        ];
        args.extend_from_slice(extra);
        let o = bench(&root(), &args);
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
    std::fs::write(
        dir.path().join("dataset.json"),
        r#"{"name": "hotel_copy",
            "format": {"columns": "frame_id ped_id x y", "separator": "tab", "frame_step": 10, "dt_s": 0.4, "units": "metres"},
            "scenes": {"hotel_copy": {"camera": "c", "test": ["rec"], "real": "hotel"}},
            "cameras": {"c": {"obstacles": "obstacles/c.json"}},
            "recordings": {"rec": {"camera": "c"}}}"#,
    )
    .unwrap();
    let ds = dir.path().display().to_string();
    let o = bench(
        &root(),
        &[
            "train",
            "--scene",
            "hotel",
            "--model",
            "hho",
            "--preset",
            "quick",
            "--augment",
            &ds,
        ],
    );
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
