//! Obstacle files: every problem reported with its field path, exit code 2 from the CLI.

use crowdbench::geometry::{ObstacleError, load_obstacles};

use crate::util::temp_file;

#[test]
fn obstacle_file_lists_every_problem() {
    let dir = tempfile::tempdir().unwrap();
    let p = temp_file(
        &dir,
        "obs.json",
        r#"{"obstacles": [
            {"kind": "lamp_post", "center": [0, 0], "radius_m": 0},
            {"kind": "bench", "center": [1, 1], "size_m": [1.6, -0.5]},
            {"kind": "car", "points": [[0, 0], [1, 1]]},
            {"kind": "shop_entrance", "points": [[0, 0], [2, 0]], "door_at_m": 1, "door_width_m": 3}
        ]}"#,
    );
    let e = load_obstacles(&p).unwrap_err();
    let m = e.to_string();
    for needle in [
        "4 problems",
        "obstacles[0].radius_m: found 0",
        "obstacles[1].size_m[1]: found -0.5",
        "obstacles[2].points: found 2 points, expected a polygon of at least 3 points",
        "obstacles[3].door_width_m: found 3, expected a door narrower than its wall",
    ] {
        assert!(m.contains(needle), "missing `{needle}` in:\n{m}");
    }
}

#[test]
fn obstacle_typo_gives_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let p = temp_file(
        &dir,
        "obs.json",
        "{\"obstacles\": [\n  {\"kind\": \"tree\", \"centre\": [0, 0]}\n]}",
    );
    let e = load_obstacles(&p).unwrap_err();
    assert!(matches!(e, ObstacleError::Parse { line: 2, .. }), "{e}");
    assert!(e.to_string().contains("unknown field `centre`"), "{e}");
}
