//! Unit tests of the obstacle format.

use super::*;

fn spec(json: &str) -> ObstacleSpec {
    serde_json::from_str(json).unwrap()
}

#[test]
fn shop_entrance_cuts_a_gap() {
    let s =
        spec(r#"{"kind":"shop_entrance","points":[[0,0],[10,0]],"door_at_m":4,"door_width_m":2}"#);
    let mut p = Vec::new();
    let o = validate_obstacle("obstacles[0]", &s, &mut p).unwrap();
    assert!(p.is_empty());
    assert!(
        !o.swept_disc_hits([4.0, -1.0], [4.0, 1.0], 0.2),
        "through the door"
    );
    assert!(
        o.swept_disc_hits([1.0, -1.0], [1.0, 1.0], 0.2),
        "through the wall"
    );
    assert_eq!(o.door.as_ref().unwrap().center, [4.0, 0.0]);
}

#[test]
fn closed_shop_outline_gap_spanning_the_start() {
    let s = spec(
        r#"{"kind":"shop_entrance","closed":true,"points":[[0,0],[4,0],[4,4],[0,4]],"door_at_m":1,"door_width_m":1}"#,
    );
    let mut p = Vec::new();
    let o = validate_obstacle("obstacles[0]", &s, &mut p).unwrap();
    assert!(!o.contains([2.0, 2.0]), "the shop is walkable");
    assert!(!o.swept_disc_hits([1.0, -1.0], [1.0, 1.0], 0.1));
    assert!(o.swept_disc_hits([3.0, -1.0], [3.0, 1.0], 0.1));
    assert!(
        o.swept_disc_hits([-1.0, 2.0], [1.0, 2.0], 0.1),
        "closing edge is a wall"
    );
}

#[test]
fn a_self_intersecting_outline_and_a_one_centimetre_door_are_refused() {
    // A bow tie: edges 0–1 and 2–3 cross.
    let s = spec(r#"{"kind":"building","points":[[0,0],[2,2],[2,0],[0,2]]}"#);
    let mut p = Vec::new();
    assert!(validate_obstacle("o", &s, &mut p).is_none());
    assert!(p[0].expected.contains("simple polygon"), "{p:?}");
    assert_eq!(p[0].value, "edges 0–1 and 2–3 crossing");
    // A concave but simple outline passes.
    let s = spec(r#"{"kind":"building","points":[[0,0],[4,0],[4,4],[2,1],[0,4]]}"#);
    let mut p = Vec::new();
    assert!(validate_obstacle("o", &s, &mut p).is_some(), "{p:?}");
    let s = spec(
        r#"{"kind":"shop_entrance","points":[[0,0],[10,0]],"door_at_m":4,"door_width_m":0.01}"#,
    );
    let mut p = Vec::new();
    assert!(validate_obstacle("o", &s, &mut p).is_none());
    assert!(p[0].expected.contains("at least 0.4 m"), "{p:?}");
}

#[test]
fn every_problem_reported() {
    let s = spec(r#"{"kind":"lamp_post","center":[1,2],"radius_m":-0.1,"size_m":[1,1]}"#);
    let mut p = Vec::new();
    assert!(validate_obstacle("obstacles[3]", &s, &mut p).is_none());
    let ats: Vec<_> = p.iter().map(|p| p.at.as_str()).collect();
    assert_eq!(ats, ["obstacles[3].size_m", "obstacles[3].radius_m"]);
    let s =
        spec(r#"{"kind":"shop_entrance","points":[[0,0],[1,0]],"door_at_m":0.5,"door_width_m":2}"#);
    let mut p = Vec::new();
    assert!(validate_obstacle("o", &s, &mut p).is_none());
    assert!(p[0].expected.contains("narrower"), "{p:?}");
    let s = spec(r#"{"kind":"building","points":[[0,0],[1,0]]}"#);
    let mut p = Vec::new();
    assert!(validate_obstacle("o", &s, &mut p).is_none());
    assert_eq!(p[0].value, "2 points");
}
