//! Bounded property tests of the three parsers (the `cargo fuzz` targets under `fuzz/` run the
//! same invariants without a bound): whatever the input, no panic, and either a clean error that
//! names the file or a value that round-trips.

use std::path::Path;

use proptest::prelude::*;

use crowdbench::data::ethucy::{format_trajectories, parse_trajectories};
use crowdbench::geometry::ObstacleFile;
use crowdbench::geometry::spec::parse_obstacles;

/// Cases per property: `FUZZ_CASES` for a long run (`FUZZ_CASES=100000 cargo test --release
/// fuzz::`), else `default` (what CI runs every time).
fn cases(default: u32) -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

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
    #![proptest_config(ProptestConfig { cases: cases(512), ..ProptestConfig::default() })]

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
    #![proptest_config(ProptestConfig { cases: cases(512), ..ProptestConfig::default() })]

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

/// A field of a scenario to overwrite, and a value for it: the paths are the shipped
/// hotel_like's, plus the size fields that once hung or aborted validation.
fn scenario_edit() -> impl Strategy<Value = (&'static str, serde_json::Value)> {
    let paths = vec![
        "/bounds/min",
        "/bounds/max",
        "/seed",
        "/flows/0/rate_per_min",
        "/flows/0/initial_count",
        "/flows/0/origin/rect",
        "/flows/0/speed",
        "/flows/0/groups/size",
        "/flows/1/destination",
        "/obstacles/0/center",
        "/obstacles/0/radius_m",
        "/simulation/dt_s",
        "/simulation/duration_s",
        "/simulation/record_step_s",
        "/standing_groups",
        "/social_force/tau_s",
        "/social_force/ped_v0_m2_s2",
        "/protocol/obs",
        "/real",
        "/name",
    ];
    let sized = prop_oneof![
        value(),
        prop::sample::select(vec![
            serde_json::json!(4_294_967_295u64),
            serde_json::json!(1_000_000),
            serde_json::json!([[-1e4, -1e4], [1e4, 1e4]]),
            serde_json::json!([{"center": [0, 0], "count": 4_294_967_295u64}]),
            serde_json::json!({"rect": [0, 0, 1, 1]}),
            serde_json::json!({"door": "shop"}),
        ]),
    ];
    (prop::sample::select(paths), sized)
}

/// The shipped hotel_like scenario, read once.
static HOTEL_LIKE: std::sync::LazyLock<serde_json::Value> = std::sync::LazyLock::new(|| {
    let text = std::fs::read_to_string(crate::util::root().join("scenarios/hotel_like.json"))
        .expect("scenarios/hotel_like.json");
    serde_json::from_str(&text).expect("valid JSON")
});

/// Sets `path` (a JSON pointer) in `doc`, creating objects on the way where the parent is one.
fn set(doc: &mut serde_json::Value, path: &str, v: serde_json::Value) {
    let (parent, key) = path.rsplit_once('/').unwrap();
    let p = if parent.is_empty() {
        Some(&mut *doc)
    } else {
        if doc.pointer(parent).is_none()
            && let Some((pp, pk)) = parent.rsplit_once('/')
            && let Some(serde_json::Value::Object(m)) = doc.pointer_mut(pp)
        {
            m.insert(pk.to_string(), serde_json::json!({}));
        }
        doc.pointer_mut(parent)
    };
    match p {
        Some(serde_json::Value::Object(m)) => {
            m.insert(key.to_string(), v);
        }
        Some(serde_json::Value::Array(a)) => {
            if let Ok(i) = key.parse::<usize>()
                && i < a.len()
            {
                a[i] = v;
            }
        }
        _ => {}
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(256), ..ProptestConfig::default() })]

    #[test]
    fn scenarios_validate_cleanly_or_round_trip(edits in prop::collection::vec(scenario_edit(), 1..4), cut in 0usize..3000) {
        use crowdbench::scenario::{ScenarioSpec, parse_scenario};
        let mut doc: serde_json::Value = HOTEL_LIKE.clone();
        for (path, v) in edits {
            set(&mut doc, path, v);
        }
        let text = serde_json::to_string_pretty(&doc).unwrap();
        let mut cut = cut.min(text.len());
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        for t in [text.as_str(), &text[..cut]] {
            match parse_scenario(Path::new("s.json"), t.as_bytes()) {
                Ok(sc) => {
                    let spec: ScenarioSpec = serde_json::from_str(t).unwrap();
                    let written = serde_json::to_string(&spec).unwrap();
                    let again = parse_scenario(Path::new("s.json"), written.as_bytes()).expect("round trip");
                    prop_assert_eq!(format!("{:?}", (&again.flows, &again.bounds, &again.timing, &again.social_force, &again.standing_groups)),
                        format!("{:?}", (&sc.flows, &sc.bounds, &sc.timing, &sc.social_force, &sc.standing_groups)));
                }
                Err(e) => prop_assert!(e.to_string().starts_with("s.json"), "{}", e),
            }
        }
    }
}
