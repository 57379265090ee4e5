//! `bench stress`: a family of levels to one report; bad families refused; a failed level
//! reported while the others run.

use std::path::Path;

use crate::util::{bench, root, stderr};

/// A short copy of the shipped lamp-post scene under `dir/name.json`, with `edit` applied.
fn level(dir: &Path, name: &str, edit: impl Fn(&mut serde_json::Value)) {
    let text =
        std::fs::read_to_string(root().join("scenarios/stress/aware/aware_1_lamp_posts.json"))
            .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v.as_object_mut().unwrap().remove("$schema");
    v["name"] = name.into();
    v["simulation"]["duration_s"] = 150.into();
    edit(&mut v);
    std::fs::write(dir.join(format!("{name}.json")), v.to_string()).unwrap();
}

fn stress_args(d: &Path, family: &Path) -> Vec<String> {
    [
        "stress",
        &family.display().to_string(),
        "--preset",
        "quick",
        "--models",
        "hho,cvm",
        "--runs",
        &d.join("runs").display().to_string(),
        "--synthetic",
        &d.join("syn").display().to_string(),
        "--out",
        &d.join("report").display().to_string(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run(d: &Path, args: &[String]) -> std::process::Output {
    bench(d, &args.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn bad_families_are_refused_with_the_files_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A prefix that matches nothing names the pattern it tried.
    let o = run(d, &stress_args(d, &d.join("nothing_here")));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("nothing_here*.json"), "{}", stderr(&o));
    // Levels that disagree on the paired real scene.
    let fam = d.join("fam");
    std::fs::create_dir(&fam).unwrap();
    level(&fam, "a_level", |v| v["real"] = "hotel".into());
    level(&fam, "b_level", |v| v["real"] = "zara1".into());
    let o = run(d, &stress_args(d, &fam));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("disagree on the real scene")
            && e.contains("a_level.json")
            && e.contains("b_level.json"),
        "{e}"
    );
    assert!(!d.join("syn").exists(), "nothing simulated");
}

#[test]
fn stress_reports_every_level_and_a_failed_one() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fam = d.join("posts");
    std::fs::create_dir(&fam).unwrap();
    level(&fam, "posts_1_one", |v| {
        let obs = v["obstacles"].as_array_mut().unwrap();
        obs.truncate(3);
    });
    level(&fam, "posts_2_three", |_| {});
    // Walkers shut in a walled box: the simulation fails (the crowd froze).
    level(&fam, "posts_3_broken", |v| {
        let boxed: serde_json::Value = serde_json::from_str(&crate::sim::trapped_scene()).unwrap();
        v["obstacles"] = boxed["obstacles"].clone();
        v["flows"] = boxed["flows"].clone();
    });
    let o = run(d, &stress_args(d, &fam.join("posts_")));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("level failed") && e.contains("posts_3_broken.json"),
        "{e}"
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("report/stress.json")).unwrap())
            .unwrap();
    assert_eq!(doc["levels"].as_array().unwrap().len(), 3);
    // hho and cvm on the two levels that ran.
    assert_eq!(doc["rows"].as_array().unwrap().len(), 4);
    assert!(doc["levels"][2]["error"].is_string());
    assert!(
        doc["levels"][1]["density"].as_f64().unwrap()
            > doc["levels"][0]["density"].as_f64().unwrap()
    );
    assert!(d.join("report/figures/collisions_vs_density.png").is_file());
    let md = std::fs::read_to_string(d.join("report/stress.md")).unwrap();
    assert!(
        md.contains("## Failures") && md.contains("posts_3_broken"),
        "{md}"
    );
}
