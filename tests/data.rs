//! Data layer: the reader's errors, the round trip, the SGAN window counts, the real obstacles.

use std::path::Path;

use crowdbench::data::ethucy::{format_trajectories, parse_trajectories, read_recording};
use crowdbench::data::obstacle_fit::obstacle_fit;
use crowdbench::data::{DataError, Dataset, Part, Protocol, Row, windows_of};
use proptest::prelude::*;

use crate::util::{root, temp_file};

fn read_err(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = temp_file(&dir, "bad.txt", text);
    let e = read_recording(&p, 10, 0.4).expect_err("must be rejected");
    let msg = e.to_string();
    assert!(msg.contains("bad.txt"), "names the file: {msg}");
    msg
}

#[test]
fn wrong_column_count_names_line() {
    let m = read_err("0\t1\t1.0\t2.0\n10\t1\t1.0\n");
    assert!(
        m.contains("bad.txt:2:") && m.contains("3 columns; expected 4"),
        "{m}"
    );
}

#[test]
fn unparsable_number_names_line_and_column() {
    let m = read_err("0\t1\t1.0\t2.0\n10\t1\tabc\t2.0\n");
    assert!(
        m.contains(":2:") && m.contains("column 3") && m.contains("`abc`"),
        "{m}"
    );
    let m = read_err("0.5\t1\t1.0\t2.0\n");
    assert!(m.contains(":1:") && m.contains("not a whole number"), "{m}");
}

#[test]
fn nan_and_infinity_rejected() {
    let m = read_err("0\t1\tNaN\t2.0\n");
    assert!(m.contains(":1:") && m.contains("not finite"), "{m}");
    let m = read_err("0\t1\t1.0\t2.0\n10\t1\t1.0\tinf\n");
    assert!(
        m.contains(":2:") && m.contains("column 4") && m.contains("not finite"),
        "{m}"
    );
}

#[test]
fn duplicate_frame_ped_names_both_lines() {
    let m = read_err("0\t1\t1.0\t2.0\n0\t2\t1.0\t2.0\n0.0\t1.0\t3.0\t2.0\n");
    assert!(
        m.contains(":3:") && m.contains("first on line 1") && m.contains("pedestrian 1"),
        "{m}"
    );
}

#[test]
fn off_step_frame_names_line() {
    let m = read_err("0\t1\t1.0\t2.0\n10\t1\t1.0\t2.0\n25\t1\t1.0\t2.0\n");
    assert!(
        m.contains(":3:") && m.contains("frame 25") && m.contains("multiples of 10"),
        "{m}"
    );
}

#[test]
fn empty_file_is_an_error() {
    let m = read_err("");
    assert!(m.contains("empty"), "{m}");
    let m = read_err("\n\n");
    assert!(m.contains("empty"), "{m}");
}

#[test]
fn missing_file_names_path() {
    let e = read_recording(Path::new("no/such/file.txt"), 10, 0.4).unwrap_err();
    assert!(matches!(e, DataError::Io { .. }));
    assert!(e.to_string().contains("no/such/file.txt"));
}

proptest! {
    #[test]
    fn writer_reader_round_trip(rows in proptest::collection::btree_map(
        (0i64..50, 0i64..20),
        (-1e4f64..1e4, -1e4f64..1e4),
        1..60,
    )) {
        let rows: Vec<Row> = rows
            .into_iter()
            .map(|((f, p), (x, y))| Row { frame: f * 10, ped: p, x, y })
            .collect();
        let text = format_trajectories(&rows);
        let back = parse_trajectories(Path::new("mem.txt"), &text, 10).unwrap();
        let mut sorted = rows.clone();
        sorted.sort_by_key(|r| (r.frame, r.ped));
        let mut back_sorted = back.clone();
        back_sorted.sort_by_key(|r| (r.frame, r.ped));
        prop_assert_eq!(back_sorted, sorted);
        // And writing what was read gives the same bytes.
        prop_assert_eq!(format_trajectories(&back), text);
    }
}

#[test]
fn real_file_round_trips_exactly() {
    let p = root().join("datasets/eth_ucy/raw/crowds_zara01.txt");
    let rec = read_recording(&p, 10, 0.4).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("z.txt");
    crowdbench::data::ethucy::write_recording(&out, &rec).unwrap();
    let back = read_recording(&out, 10, 0.4).unwrap();
    assert_eq!(back.rows, rec.rows);
    assert_eq!(rec.rows.len(), 5153);
}

/// The SGAN test counts (DESIGN.md, datasets README): windows / pedestrian samples.
#[test]
fn sgan_window_counts_on_test_splits() {
    let ds = Dataset::open(root().join("datasets/eth_ucy").to_str().unwrap()).unwrap();
    let expected = [
        ("eth", 70, 181),
        ("hotel", 301, 1053),
        ("univ", 947, 24334),
        ("zara1", 602, 2253),
        ("zara2", 921, 5833),
    ];
    for (scene, w, a) in expected {
        let recs = ds.load(scene, Part::Test).unwrap();
        let wins = windows_of(&recs, &Protocol::default());
        let agents: usize = wins.iter().map(|w| w.agents.len()).sum();
        println!("{scene}: {} windows / {agents} samples", wins.len());
        assert_eq!((wins.len(), agents), (w, a), "{scene}");
    }
}

#[test]
fn train_and_val_counts_match_reference() {
    // Reference from datasets/eth_ucy/STATS.txt (an independent implementation of the rule).
    let ds = Dataset::open(root().join("datasets/eth_ucy").to_str().unwrap()).unwrap();
    for (scene, part, w, a) in [
        ("hotel", Part::Train, 2594, 29152),
        ("univ", Part::Val, 530, 2708),
    ] {
        let recs = ds.load(scene, part).unwrap();
        let wins = windows_of(&recs, &Protocol::default());
        let agents: usize = wins.iter().map(|w| w.agents.len()).sum();
        assert_eq!((wins.len(), agents), (w, a), "{scene} {part:?}");
    }
}

#[test]
fn test_scene_never_in_its_training_split() {
    let ds = Dataset::open(root().join("datasets/eth_ucy").to_str().unwrap()).unwrap();
    for scene in ds.scenes() {
        let test: Vec<String> = ds.scene(&scene).unwrap().test.clone();
        for part in [Part::Train, Part::Val] {
            for f in ds.split_files(&scene, part).unwrap() {
                let stem = f.file_stem().unwrap().to_string_lossy().into_owned();
                let rec = crowdbench::data::dataset::recording_of(&stem).to_string();
                assert!(!test.contains(&rec), "{scene}: {rec} in {part:?}");
            }
        }
    }
}

/// The curated obstacles fit the tracks: < 0.5 % of ground-truth positions inside an obstacle
/// and < 0.5 % of steps through a wall, in every scene; and the card carries the measured
/// figure (so it cannot drift from the data).
#[test]
fn curated_obstacles_fit_ground_truth() {
    let ds = Dataset::open(root().join("datasets/eth_ucy").to_str().unwrap()).unwrap();
    for scene in ds.scenes() {
        let recs = ds.load(&scene, Part::Test).unwrap();
        assert!(
            recs.iter().all(|r| !r.obstacles.is_empty()),
            "{scene} has obstacles"
        );
        let fit = obstacle_fit(&recs);
        println!(
            "{scene}: {:.3} % inside, {:.3} % crossing",
            fit.inside_pct, fit.wall_crossing_pct
        );
        assert!(fit.inside_pct < 0.5, "{scene}: {fit:?}");
        assert!(fit.wall_crossing_pct < 0.5, "{scene}: {fit:?}");
        let card = &ds.card.scenes[&scene].extra["obstacle_fit"];
        assert_eq!(
            card["positions_inside"], fit.positions_inside,
            "{scene} card"
        );
        assert_eq!(
            card["steps_crossing_walls"], fit.steps_crossing_walls,
            "{scene} card"
        );
    }
}

#[test]
fn zara_shop_door_is_not_a_collision() {
    // Walking into the shop through the door gap: inside the outline, but no obstacle.
    let ds = Dataset::open(root().join("datasets/eth_ucy").to_str().unwrap()).unwrap();
    let recs = ds.load("zara1", Part::Test).unwrap();
    let shop = recs[0]
        .obstacles
        .iter()
        .find(|o| o.label == "shop")
        .unwrap();
    assert!(!shop.contains([3.0, 11.0]));
    assert!(
        !shop.swept_disc_hits([0.8, 7.0], [0.8, 9.0], 0.2),
        "through the door"
    );
    assert!(
        shop.swept_disc_hits([5.0, 7.0], [5.0, 9.0], 0.2),
        "through the shop front"
    );
}
