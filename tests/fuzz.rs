//! Bounded property tests of the three parsers (the `cargo fuzz` targets under `fuzz/` run the
//! same invariants without a bound): whatever the input, no panic, and either a clean error that
//! names the file or a value that round-trips.

use std::path::Path;

use proptest::prelude::*;

use crowdbench::data::ethucy::{format_trajectories, parse_trajectories};
use crowdbench::geometry::ObstacleFile;
use crowdbench::geometry::spec::parse_obstacles;

/// A token of a trajectory line: numbers of every kind, and garbage.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        (0i64..2000).prop_map(|i| (i * 10).to_string()),
        (-50.0f64..50.0).prop_map(|x| x.to_string()),
        prop::sample::select(vec![
            "nan",
            "inf",
            "-inf",
            "1e308",
            "-0",
            "780.0",
            "780.5",
            "1e5",
            "100001",
            "",
            "x",
            "\u{feff}0",
            "9007199254740993",
            "0x10",
            "1_0",
        ])
        .prop_map(str::to_string),
    ]
}

fn line() -> impl Strategy<Value = String> {
    (
        prop::collection::vec(token(), 0..6),
        prop::sample::select(vec!["\t", " ", "  ", " \t"]),
        prop::bool::ANY,
    )
        .prop_map(|(cols, sep, cr)| cols.join(sep) + if cr { "\r" } else { "" })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn tracks_parse_cleanly_or_round_trip(lines in prop::collection::vec(line(), 0..30), step in -2i64..12) {
        let text = lines.join("\n");
        match parse_trajectories(Path::new("f.txt"), &text, step) {
            Ok(rows) => {
                let again = parse_trajectories(Path::new("f.txt"), &format_trajectories(&rows), step)
                    .expect("what was written reads back");
                prop_assert_eq!(again, rows);
            }
            Err(e) => prop_assert!(e.to_string().starts_with("f.txt"), "{}", e),
        }
    }
}

/// A JSON value for an obstacle field: numbers of every size, points, strings, nulls.
fn value() -> impl Strategy<Value = serde_json::Value> {
    let num = prop_oneof![
        (-20.0f64..20.0).prop_map(serde_json::Value::from),
        prop::sample::select(vec![0.0, -1.0, 1e-9, 1e300, -1e300, 0.01, 1.7])
            .prop_map(serde_json::Value::from),
    ];
    let point = (num.clone(), num.clone()).prop_map(|(a, b)| serde_json::json!([a, b]));
    prop_oneof![
        num,
        point.clone(),
        prop::collection::vec(point, 0..6).prop_map(serde_json::Value::from),
        prop::sample::select(vec!["shop", "", "x"]).prop_map(serde_json::Value::from),
        Just(serde_json::Value::Null),
        prop::bool::ANY.prop_map(serde_json::Value::from),
    ]
}

fn obstacle() -> impl Strategy<Value = serde_json::Value> {
    let kinds = vec![
        "lamp_post",
        "tree",
        "bench",
        "wall",
        "building",
        "car",
        "shop_entrance",
        "rock",
    ];
    let fields = vec![
        "center",
        "radius_m",
        "size_m",
        "angle_deg",
        "points",
        "closed",
        "door_at_m",
        "door_width_m",
        "label",
        "note",
        "extra",
    ];
    (
        prop::sample::select(kinds),
        prop::collection::vec((prop::sample::select(fields), value()), 0..6),
    )
        .prop_map(|(kind, fs)| {
            let mut o = serde_json::Map::new();
            o.insert("kind".into(), kind.into());
            for (k, v) in fs {
                o.insert(k.into(), v);
            }
            serde_json::Value::Object(o)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn obstacle_files_parse_cleanly_or_round_trip(obstacles in prop::collection::vec(obstacle(), 0..5), cut in 0usize..400) {
        let doc = serde_json::json!({"obstacles": obstacles});
        let text = doc.to_string();
        // The whole document, and a truncated one.
        for t in [text.as_str(), &text[..cut.min(text.len())]] {
            match parse_obstacles(Path::new("o.json"), t) {
                Ok(parsed) => {
                    let file: ObstacleFile = serde_json::from_str(t).unwrap();
                    let written = serde_json::to_string(&file).unwrap();
                    let again = parse_obstacles(Path::new("o.json"), &written).expect("round trip");
                    prop_assert_eq!(again.len(), parsed.len());
                    for (a, b) in again.iter().zip(&parsed) {
                        prop_assert_eq!((&a.kind, &a.label, &a.geometry, &a.door), (&b.kind, &b.label, &b.geometry, &b.door));
                    }
                }
                Err(e) => prop_assert!(e.to_string().starts_with("o.json"), "{}", e),
            }
        }
    }
}
