//! `bench run`: a scenario to a report, its caches, its determinism and its atomic write.

use std::path::{Path, PathBuf};

use crate::util::{bench, root, stderr};

/// A short copy of the shipped hotel_like scenario (900 s recorded: its test part holds a few
/// dozen windows, 40 at seed 7 and 32 at seed 8; at 600 s the steered crowd's seed 7 had none:
/// no 20 frames with two walkers in view) in `dir`, with `seed`.
fn short_scenario(dir: &Path, seed: u64) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenarios/hotel_like.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["seed"] = seed.into();
    v["simulation"]["duration_s"] = 900.into();
    v.as_object_mut().unwrap().remove("$schema");
    let p = dir.join("hotel_short.json");
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    p
}

fn run_args<'a>(dir: &'a Path, scenario: &'a Path, out: &'a str) -> Vec<String> {
    vec![
        "run".into(),
        scenario.display().to_string(),
        "--preset".into(),
        "quick".into(),
        "--runs".into(),
        dir.join("runs").display().to_string(),
        "--synthetic".into(),
        dir.join("synthetic").display().to_string(),
        "--real-dataset".into(),
        root().join("datasets/eth_ucy").display().to_string(),
        "--out".into(),
        dir.join(out).display().to_string(),
    ]
}

fn bench_run(dir: &Path, args: &[String]) -> String {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = bench(dir, &a);
    assert!(o.status.success(), "{}", stderr(&o));
    stderr(&o)
}

/// The report's files, the timing section taken out of report.json and report.md.
fn report_bytes(out: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let md = md.split("\n## Timing").next().unwrap().to_string();
    let mut files = vec![
        ("report.json".into(), serde_json::to_vec(&v).unwrap()),
        ("report.md".into(), md.into_bytes()),
    ];
    let mut figs: Vec<PathBuf> = std::fs::read_dir(out.join("figures"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    figs.sort();
    for f in figs {
        files.push((
            f.file_name().unwrap().to_string_lossy().into_owned(),
            std::fs::read(&f).unwrap(),
        ));
    }
    files
}

/// The whole job at `quick` on a short hotel_like: the report is complete; a second run reuses
/// every cache and writes the same report; `--fresh` recomputes everything and gets the same
/// bytes; a changed scenario invalidates the synthetic side only.
#[test]
fn run_report_caches_and_determinism() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sc = short_scenario(d, 7);
    let first = bench_run(d, &run_args(d, &sc, "report_a"));
    assert!(
        first.contains("[2/6] simulate hotel_like: simulated"),
        "{first}"
    );
    assert!(first.contains("estimated time"), "{first}");
    assert_eq!(first.matches(": trained (").count(), 4, "{first}");
    let out = d.join("report_a");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    // (hh, hho) × (trained on synthetic, real) + 2 baselines, each on both test sets.
    assert_eq!(doc["rows"].as_array().unwrap().len(), 12);
    assert_eq!(doc["transfer"].as_array().unwrap().len(), 4);
    assert_eq!(doc["runs"].as_array().unwrap().len(), 4);
    let hho = doc["transfer"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["model"] == "hho")
        .unwrap();
    for cell in hho["cells"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap())
    {
        assert!(cell["ade_m"].as_f64().is_some(), "{hho}");
    }
    assert!(doc["provenance"]["git_commit"].is_string());
    // The CPU is recorded beside the figures (they depend on it: crate::machine), in the
    // report and in every run's run.json.
    let cpu = &doc["provenance"]["cpu"];
    assert!(
        cpu["model"].is_string() && cpu["features"].is_array(),
        "{cpu}"
    );
    let run_dir = d.join(doc["runs"][0]["dir"].as_str().unwrap());
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(&info["cpu"], cpu, "{info}");
    // One draw: no draws section, and the summary says it is one sample.
    assert!(doc.get("draws").is_none() && doc.get("draw_spreads").is_none());
    assert_eq!(doc["runs"][0]["training_revision"], 1);
    assert_eq!(doc["test_sets"][1]["scene"], "hotel");
    let dists = doc["crowd_stats"]["distances"].as_array().unwrap();
    assert!(
        dists
            .iter()
            .any(|d| d["name"] == "speed_m_s" && d["w1"].is_number())
    );
    let figures = doc["figures"].as_array().unwrap();
    assert!(figures.len() >= 6, "{figures:?}");
    for f in figures {
        for ext in ["png", "svg"] {
            let p = out
                .join("figures")
                .join(format!("{}.{ext}", f["stem"].as_str().unwrap()));
            assert!(p.is_file(), "{}", p.display());
        }
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for section in [
        "## Metrics on the synthetic test set",
        "## Metrics on the real test set",
        "## Transfer",
        "## Obstacle-critical agents",
        "## Crowd statistics",
        "![",
        "## Provenance",
        "Preset `quick`",
        "- One draw of the synthetic crowd (seed 7)",
    ] {
        assert!(md.contains(section), "{section} missing:\n{md}");
    }
    assert!(!md.contains("draws of the synthetic crowd"), "{md}");
    synthetic_epochs_hold_the_real_runs_agents(d, &doc, &md);

    // Warm caches: nothing is simulated, trained or evaluated again; the same report.
    let again = bench_run(d, &run_args(d, &sc, "report_a"));
    assert!(again.contains("simulate hotel_like: cached"), "{again}");
    assert_eq!(again.matches(": reused (").count(), 4, "{again}");
    assert!(again.contains("12 cached, 0 to compute"), "{again}");
    let a = report_bytes(&out);

    // --fresh: everything recomputed, the same bytes apart from the timing.
    let fresh = {
        let mut args = run_args(d, &sc, "report_b");
        args.push("--fresh".into());
        bench_run(d, &args)
    };
    assert!(fresh.contains("simulate hotel_like: simulated"), "{fresh}");
    assert_eq!(fresh.matches(": trained (").count(), 4, "{fresh}");
    let b = report_bytes(&d.join("report_b"));
    assert_eq!(a.len(), b.len());
    for ((na, ba), (nb, bb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(ba == bb, "{na} differs between a cached and a fresh run");
    }

    // A changed scenario: re-simulated, the synthetic runs retrained (beside the old ones,
    // which are kept), the real runs reused.
    let sc2 = short_scenario(d, 8);
    let changed = bench_run(d, &run_args(d, &sc2, "report_c"));
    assert!(
        changed.contains("simulate hotel_like: simulated"),
        "{changed}"
    );
    assert_eq!(
        changed.matches("/hotel_like: trained (").count(),
        2,
        "{changed}"
    );
    assert_eq!(
        changed.matches("eth_ucy/hotel: reused (").count(),
        2,
        "{changed}"
    );
    assert!(
        d.join("runs/hotel_like/hotel_like/hh_quick/run.json")
            .is_file()
    );
}

#[test]
fn run_refuses_bad_input_before_writing_anything() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // No paired real scene.
    let sc = short_scenario(d, 7);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sc).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("real");
    let no_real = d.join("no_real.json");
    std::fs::write(&no_real, v.to_string()).unwrap();
    let o = bench(
        d,
        &run_args(d, &no_real, "r")
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("real: missing"), "{}", stderr(&o));
    // An unknown real scene names the scenes there are.
    v["real"] = "paris".into();
    std::fs::write(&no_real, v.to_string()).unwrap();
    let o = bench(
        d,
        &run_args(d, &no_real, "r")
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // (validation refuses an unknown `real` already; either message names the known scenes)
    assert!(stderr(&o).contains("hotel"), "{}", stderr(&o));
    // An output that is somebody's directory is refused before the long run.
    std::fs::create_dir_all(d.join("mine")).unwrap();
    std::fs::write(d.join("mine/notes.txt"), "mine").unwrap();
    let o = bench(
        d,
        &run_args(d, &sc, "mine")
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("not a report written by bench"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(d.join("mine/notes.txt")).unwrap(),
        "mine"
    );
    assert!(
        !d.join("synthetic").exists(),
        "nothing simulated on bad input"
    );
    assert!(!d.join("runs").exists(), "nothing trained on bad input");
}

#[test]
fn report_write_is_atomic_and_cleans_after_a_killed_writer() {
    use crowdbench::report::ReportError;
    use crowdbench::report::output::{clean_leftovers, write_dir_atomic, write_file};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    write_dir_atomic(&out, |d| write_file(d, "report.json", b"first")).unwrap();
    // A writer that fails half-way leaves the previous report whole, and no temporary files.
    let failed = write_dir_atomic(&out, |d| {
        write_file(d, "report.json", b"second")?;
        Err(ReportError::Draw {
            figure: "x".into(),
            message: "boom".into(),
        })
    });
    assert!(failed.is_err());
    assert_eq!(std::fs::read(out.join("report.json")).unwrap(), b"first");
    let names = |p: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(p)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(dir.path()), vec!["rep"]);
    // A writer killed between its two renames (pid 4194304 is above Linux's pid_max, never
    // alive): the previous report moved aside is put back, its temporary directory removed.
    std::fs::rename(&out, dir.path().join(".rep.old-4194304")).unwrap();
    std::fs::create_dir(dir.path().join(".rep.tmp-4194304")).unwrap();
    clean_leftovers(dir.path(), "rep");
    assert_eq!(names(dir.path()), vec!["rep"]);
    assert_eq!(std::fs::read(out.join("report.json")).unwrap(), b"first");
    // Errors name the target, not the temporary directory.
    let err = write_dir_atomic(&out, |d| {
        write_file(d, "report.json", b"a file")?;
        write_file(&d.join("report.json"), "x", b"below a file")
    })
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("rep/report.json") && !err.contains(".tmp-"),
        "{err}"
    );
}

/// A scenario a user writes from the JSON Schema (a corridor with a bench and a lamp post,
/// paired with zara1) goes through `bench run` like the shipped ones.
#[test]
fn run_on_a_scenario_written_from_the_schema() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sc = d.join("corridor.json");
    std::fs::write(
        &sc,
        r#"{
  "name": "my_corridor",
  "description": "A 16 m x 6 m corridor with a bench and a lamp post in the way, walked both ways.",
  "seed": 3,
  "real": "zara1",
  "bounds": {"min": [0, 0], "max": [16, 6]},
  "obstacles": [
    {"kind": "wall", "points": [[0, 0], [16, 0]]},
    {"kind": "wall", "points": [[0, 6], [16, 6]]},
    {"kind": "bench", "center": [6, 2], "size_m": [1.6, 0.5], "angle_deg": 0},
    {"kind": "lamp_post", "center": [11, 4], "radius_m": 0.15}
  ],
  "flows": [
    {"origin": {"rect": [0, 0.5, 1, 5.5]}, "destination": {"rect": [15, 0.5, 16, 5.5]}, "rate_per_min": 20},
    {"origin": {"rect": [15, 0.5, 16, 5.5]}, "destination": {"rect": [0, 0.5, 1, 5.5]}, "rate_per_min": 20}
  ],
  "simulation": {"duration_s": 200}
}"#,
    )
    .unwrap();
    let mut args = run_args(d, &sc, "report");
    args.extend(["--models".to_string(), "hho,cvm".to_string()]);
    let log = bench_run(d, &args);
    assert!(log.contains("paired with"), "{log}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("report/report.json")).unwrap())
            .unwrap();
    assert_eq!(doc["scenario"]["name"], "my_corridor");
    assert_eq!(doc["test_sets"][1]["scene"], "zara1");
    // hho trained twice, each tested twice, plus cvm on both.
    assert_eq!(doc["rows"].as_array().unwrap().len(), 6);
}

/// `--seeds 2`: the crowd drawn again at the next seed, simulated, trained on and tested; the
/// report gives both draws, the first equal to the sections above; the second draw is the crowd
/// of the same scenario file at that seed; a second run takes everything from the caches; a
/// seed count out of range is refused before anything runs.
#[test]
fn run_with_seeds_adds_the_draws() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sc = short_scenario(d, 7);
    let mut args = run_args(d, &sc, "report");
    args.extend(["--seeds".into(), "2".into()]);
    let first = bench_run(d, &args);
    assert!(
        first.contains("draws: 1 more crowd of hotel_like (seeds 8)"),
        "{first}"
    );
    assert!(
        first.contains("hotel_like_seed8/hotel_like_seed8: trained ("),
        "{first}"
    );
    let out = d.join("report");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let draws = doc["draws"].as_array().unwrap();
    assert_eq!(draws.len(), 2);
    assert_eq!(draws[0]["seed"], 7);
    assert_eq!(draws[1]["seed"], 8);
    assert_eq!(draws[1]["scenario"], "hotel_like_seed8");
    // hh and hho trained on the draw, on both test sets, and the two baselines on both.
    assert_eq!(draws[1]["cells"].as_array().unwrap().len(), 8);
    assert_eq!(draws[1]["runs"].as_array().unwrap().len(), 2);
    // The first draw's cells are the transfer matrix's.
    let transfer = doc["transfer"].as_array().unwrap();
    let hho = transfer.iter().find(|t| t["model"] == "hho").unwrap();
    let cell = |draw: &serde_json::Value, model: &str, test: &str| {
        draw["cells"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["model"] == model && c["test"] == test && c["trained_on"] != "real")
            .unwrap()["ade_m"]
            .clone()
    };
    assert_eq!(cell(&draws[0], "hho", "real"), hho["cells"][0][1]["ade_m"]);
    assert_eq!(
        cell(&draws[0], "hho", "synthetic"),
        hho["cells"][0][0]["ade_m"]
    );
    // Both learned models on both sides, and the two baselines on the synthetic side.
    let spreads = doc["draw_spreads"].as_array().unwrap();
    assert_eq!(spreads.len(), 6);
    let hho_real = spreads
        .iter()
        .find(|s| s["model"] == "hho" && s["test"] == "real")
        .unwrap();
    let a = [&draws[0], &draws[1]].map(|dr| cell(dr, "hho", "real").as_f64().unwrap());
    assert_eq!(
        hho_real["median_ade_m"].as_f64().unwrap(),
        (a[0] + a[1]) / 2.0
    );
    assert_eq!(hho_real["min_ade_m"].as_f64().unwrap(), a[0].min(a[1]));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("## Over 2 draws of the synthetic crowd"),
        "{md}"
    );
    assert!(md.contains("| seed 7 | seed 8 |"), "{md}");
    assert!(out.join("figures/draws.png").is_file());

    // The draw is the crowd the scenario file gives at seed 8 (named apart, the same tracks).
    let card: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.join("synthetic_seed8/dataset.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(card["provenance"]["seed"], 8);
    let other = d.join("seed8");
    std::fs::create_dir(&other).unwrap();
    let o = bench(
        d,
        &[
            "simulate",
            short_scenario(&other, 8).to_str().unwrap(),
            "--out",
            d.join("file_seed8").to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let tracks = |p: PathBuf| std::fs::read(p).unwrap();
    assert_eq!(
        tracks(d.join("synthetic_seed8/splits/hotel_like_seed8/test/hotel_like_seed8.txt")),
        tracks(d.join("file_seed8/splits/hotel_like/test/hotel_like.txt"))
    );

    // Warm caches: every draw reused.
    let a = report_bytes(&out);
    let again = bench_run(d, &args);
    assert!(again.contains("draw seed 8: cached"), "{again}");
    assert!(!again.contains(": trained ("), "{again}");
    assert_eq!(report_bytes(&out), a);

    for bad in ["0", "21"] {
        let mut args = run_args(d, &sc, "report_bad");
        args.extend(["--seeds".into(), bad.into()]);
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = bench(d, &a);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(&format!("--seeds: {bad}; expected 1 to 20")));
        assert!(!d.join("report_bad").exists());
    }
}

/// The synthetic runs' windows per epoch are the preset's scaled by the real training windows'
/// mean agent count over the synthetic ones' (`pipeline::budget`), the real runs' the preset's;
/// the report says both.
fn synthetic_epochs_hold_the_real_runs_agents(d: &Path, doc: &serde_json::Value, md: &str) {
    use crowdbench::data::{Dataset, Part};
    use crowdbench::pipeline::budget::agents_per_window;
    let mean = |ds: &Dataset, scene: &str| agents_per_window(&ds.load(scene, Part::Train).unwrap());
    let syn = Dataset::open_dir(&d.join("synthetic")).unwrap();
    let real = Dataset::open_dir(&root().join("datasets/eth_ucy")).unwrap();
    let (syn_mean, real_mean) = (
        mean(&syn, "hotel_like").unwrap(),
        mean(&real, "hotel").unwrap(),
    );
    // The short hotel crowd is sparse beside the other four scenes' windows.
    assert!(real_mean > 2.0 * syn_mean, "{real_mean} against {syn_mean}");
    let expected = (96.0 * real_mean / syn_mean).round() as u64;
    for run in doc["runs"].as_array().unwrap() {
        let windows = run["config"]["train_windows_per_epoch"].as_u64().unwrap();
        match run["trained_on"].as_str().unwrap() {
            "synthetic" => assert_eq!(windows, expected, "{run}"),
            _ => assert_eq!(windows, 96, "{run}"),
        }
    }
    let clause = format!(
        "96 training windows per epoch on the real split and {expected} on the synthetic one"
    );
    assert!(md.contains(&clause), "{clause} missing:\n{md}");
}
