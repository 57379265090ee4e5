//! Crowd statistics (`data::stats`, `bench stats`): which recordings are used, the figures of a
//! real scene, a synthetic run against its real counterpart, and bad input.

use std::path::Path;

use crowdbench::data::Dataset;
use crowdbench::data::stats::{StatsPart, compare, crowd_stats, load_stats_input};
use crowdbench::scenario::parse_scenario;
use crowdbench::sim::dataset::write_dataset;
use crowdbench::sim::simulate;

use crate::util::{bench, root, stderr, stdout};

#[test]
fn real_scene_uses_its_full_test_recording() {
    let ds = Dataset::open("eth_ucy").unwrap();
    let input = load_stats_input(&ds, Some("univ"), StatsPart::Auto).unwrap();
    assert_eq!(input.part, StatsPart::Test);
    let names: Vec<&str> = input.recordings.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["students001", "students003"]);
    // hotel: biwi_hotel.txt has 6543 rows of 389 pedestrians (dataset README); 6543 − 389 = 6154
    // consecutive pairs, so 6154 speed samples. Its standing share is about 22 % (issue 11).
    let hotel = load_stats_input(&ds, Some("hotel"), StatsPart::Auto).unwrap();
    let st = crowd_stats(&hotel.recordings);
    assert_eq!(st.get("speed_m_s").unwrap().summary.n, 6154);
    assert_eq!(st.get("duration_s").unwrap().summary.n, 389);
    let standing = st.get("standing").unwrap().summary.mean.unwrap();
    println!("hotel standing share {standing}");
    assert!((0.2..0.25).contains(&standing), "{standing}");
}

#[test]
fn part_all_joins_each_recording_back_together() {
    // hotel's `all`: the test recording plus the train and val pieces of the seven others,
    // joined: the eight raw recordings, 5492 + 6543 + … rows (STATS.txt), each once.
    let ds = Dataset::open("eth_ucy").unwrap();
    let input = load_stats_input(&ds, Some("hotel"), StatsPart::All).unwrap();
    assert_eq!(input.recordings.len(), 8);
    let rows: usize = input.recordings.iter().map(|r| r.rows.len()).sum();
    assert_eq!(
        rows,
        5492 + 6543 + 5153 + 9722 + 5005 + 21813 + 17953 + 2747
    );
}

#[test]
fn synthetic_dataset_is_measured_as_one_whole_run() {
    // A 60 s corridor run: `auto` takes all parts, joined into one recording whose rows are
    // every recorded row of the run.
    let text = r#"{"name": "corr", "seed": 3, "bounds": {"min": [0, 0], "max": [20, 6]},
        "flows": [{"origin": {"rect": [0, 0.5, 0.6, 5.5]}, "destination": {"rect": [19.4, 0, 20, 6]}, "rate_per_min": 20}],
        "simulation": {"duration_s": 60}}"#;
    let sc = parse_scenario(Path::new("corr.json"), text.as_bytes()).unwrap();
    let out = simulate(&sc, &mut |_, _| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let ds_dir = dir.path().join("corr");
    write_dataset(&ds_dir, &sc, &out).unwrap();
    let ds = Dataset::open_dir(&ds_dir).unwrap();
    let input = load_stats_input(&ds, None, StatsPart::Auto).unwrap();
    assert_eq!(input.part, StatsPart::All);
    assert_eq!(input.recordings.len(), 1);
    assert_eq!(input.recordings[0].rows.len(), out.recording.rows.len());
    let a = crowd_stats(std::slice::from_ref(&out.recording));
    let b = crowd_stats(&input.recordings);
    // The same tracks (positions rounded to 0.1 mm in both), so every distance is 0.
    for d in compare(&a, &b) {
        assert!(d.w1.is_none_or(|w| w < 1e-9), "{} {:?}", d.name, d.w1);
    }
}

#[test]
fn bench_stats_side_by_side_writes_json() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("s.json");
    let o = bench(
        &root(),
        &[
            "stats",
            "--dataset",
            "eth_ucy",
            "--scene",
            "zara1",
            "--against",
            "eth_ucy",
            "--against-scene",
            "zara2",
            "--json",
            json.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.contains("crowds_zara01") && s.contains("crowds_zara02"),
        "{s}"
    );
    assert!(
        s.contains("| turn_deg_nn_0.5_0.75 |") && s.contains("W1/σ(A)"),
        "{s}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let d = v["distances"].as_array().unwrap();
    assert_eq!(d.len(), 15);
    assert!(d.iter().all(|x| x["w1"].as_f64().is_some_and(|w| w >= 0.0)));
}

#[test]
fn bench_stats_without_scene_on_a_multi_scene_dataset_exits_2() {
    let o = bench(&root(), &["stats", "--dataset", "eth_ucy"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("pass --scene") && e.contains("hotel"), "{e}");
}

#[test]
fn eth_at_its_true_rate_walks_at_a_walking_pace() {
    // datasets/eth_true_rate (tools/eth_true_rate.py): the EWAP obsmat's own samples, every 6
    // frames = 0.4 s, the same 360 people as eth_ucy's biwi_eth. Read at that rate the median
    // speed is about 1.47 m/s (the obsmat velocity columns: 1.38 m/s mean), where the benchmark's
    // file gives about 2.45 (caveat C1); the benchmark's eth is left as it is.
    let ds = Dataset::open("eth_true_rate").unwrap();
    assert_eq!(ds.scenes(), vec!["eth".to_string()]);
    assert_eq!((ds.card.format.frame_step, ds.card.format.dt_s), (6, 0.4));
    let input = load_stats_input(&ds, None, StatsPart::Auto).unwrap();
    assert_eq!(input.part, StatsPart::Test);
    assert_eq!(input.recordings.len(), 1);
    let rec = &input.recordings[0];
    assert_eq!((rec.rows.len(), rec.num_peds()), (8908, 360));
    assert_eq!(rec.obstacles.len(), 3, "the eth walls come along");
    let true_rate = crowd_stats(&input.recordings);
    let fast = crowd_stats(
        &load_stats_input(
            &Dataset::open("eth_ucy").unwrap(),
            Some("eth"),
            StatsPart::Auto,
        )
        .unwrap()
        .recordings,
    );
    let median =
        |s: &crowdbench::data::stats::CrowdStats| s.get("speed_m_s").unwrap().summary.p50.unwrap();
    println!(
        "median speed: true rate {}, benchmark file {}",
        median(&true_rate),
        median(&fast)
    );
    assert!((1.4..1.55).contains(&median(&true_rate)));
    assert!((2.3..2.6).contains(&median(&fast)));
    // The CLI reads it by name, like eth_ucy.
    let o = bench(&root(), &["stats", "--dataset", "eth_true_rate"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o)
            .contains("biwi_eth_true_rate (8908 rows, 360 pedestrians, dt 0.4 s, frame step 6)"),
        "{}",
        stdout(&o)
    );
}
