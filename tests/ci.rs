//! `bench ci`: the summary, and gates that fail when a threshold is tightened past what was
//! measured.

use std::path::Path;

use crate::util::{bench, root, stderr};

fn short(dir: &Path, src: &str, name: &str, secs: u64) -> String {
    let text = std::fs::read_to_string(root().join(src)).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v.as_object_mut().unwrap().remove("$schema");
    v["name"] = name.into();
    v["simulation"]["duration_s"] = secs.into();
    let p = dir.join(format!("{name}.json"));
    std::fs::write(&p, v.to_string()).unwrap();
    p.display().to_string()
}

fn ci(d: &Path, extra: &[&str]) -> std::process::Output {
    let scenario = short(d, "scenarios/hotel_like.json", "hotel_short", 200);
    std::fs::create_dir_all(d.join("fam")).unwrap();
    short(
        &d.join("fam"),
        "scenarios/stress/aware/aware_1_lamp_posts.json",
        "posts_a",
        120,
    );
    short(
        &d.join("fam"),
        "scenarios/stress/aware/aware_2_bench.json",
        "posts_b",
        120,
    );
    let mut args: Vec<String> = [
        "ci",
        "--models",
        "hho,cvm",
        "--scenarios",
        &scenario,
        "--families",
        &d.join("fam").display().to_string(),
        "--out",
        &d.join("ci").display().to_string(),
        "--runs",
        &d.join("runs").display().to_string(),
        "--synthetic",
        &d.join("syn").display().to_string(),
        "--real-dataset",
        &root().join("datasets/eth_ucy").display().to_string(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.extend(extra.iter().map(|s| s.to_string()));
    bench(d, &args.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn ci_gates_pass_at_the_measured_values_and_fail_when_tightened() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let gates = d.join("gates.json");
    let o = ci(d, &["--record-gates", &gates.display().to_string()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = std::fs::read_to_string(d.join("ci/summary.md")).unwrap();
    for part in [
        "### hotel_short",
        "### fam",
        "syn → real",
        "W1 / sd",
        "## CVM on the real test parts",
    ] {
        assert!(summary.contains(part), "{part} missing:\n{summary}");
    }
    assert!(d.join("ci/hotel_short/report.md").is_file());
    assert!(
        d.join("ci/stress_fam/figures/collisions_vs_density.png")
            .is_file()
    );
    // The recorded gates pass (the runs are cached now).
    let o = ci(d, &["--gates", &gates.display().to_string()]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A learned-ADE threshold tightened below the measured value fails, naming the gate and
    // its numbers; so does a crowd-statistic threshold.
    let mut g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&gates).unwrap()).unwrap();
    let t = &mut g["learned_ade"]["thresholds"][0];
    t["ade_m"] = (t["ade_m"].as_f64().unwrap() - 0.5).into();
    let s = &mut g["crowd_stats"]["thresholds"][0];
    s["w1_over_sigma"] = (s["w1_over_sigma"].as_f64().unwrap() * 0.5 - 0.05).into();
    std::fs::write(&gates, g.to_string()).unwrap();
    let o = ci(d, &["--gates", &gates.display().to_string()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("gate failed: learned_ade hotel_short: hho"),
        "{e}"
    );
    assert!(e.contains("gate failed: crowd_stats hotel_short:"), "{e}");
    assert!(e.contains("measured") && e.contains("limit"), "{e}");
    // A gates file with an unknown field is bad input, before any work.
    g["surprise"] = 1.into();
    std::fs::write(&gates, g.to_string()).unwrap();
    let o = ci(d, &["--gates", &gates.display().to_string()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("gates.json"), "{}", stderr(&o));
}
