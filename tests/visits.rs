//! Visitors: people who appear at a place, stand there a while and vanish where they stood
//! (the real scenes' standers, as `bench calibrate` writes them: a flow whose origin and
//! destination are the dwell spot's square).

use std::path::Path;

use crowdbench::scenario::parse_scenario;
use crowdbench::sim::simulate;

/// Visitors arriving 6 a minute in the 1.5 m square around (10, 3) of a 20 m × 6 m street,
/// each staying `stay` s, while 10 a minute walk past along its south side (a crowd of
/// visitors alone is, by the simulator's own check, a frozen one).
fn visits(stay: [f64; 2]) -> String {
    format!(
        r#"{{"name": "visits", "seed": 3,
        "bounds": {{"min": [0, 0], "max": [20, 6]}},
        "obstacles": [],
        "flows": [{{"origin": {{"rect": [9.25, 2.25, 10.75, 3.75]}},
                   "destination": {{"rect": [9.25, 2.25, 10.75, 3.75]}}, "rate_per_min": 6,
                   "dwell": {{"fraction": 1, "spots": [[10, 3]], "duration_s": [{}, {}]}}}},
                  {{"origin": {{"rect": [0, 0.3, 0.5, 1.3]}}, "destination": {{"rect": [19.5, 0, 20, 1.6]}},
                   "rate_per_min": 10}}],
        "simulation": {{"duration_s": 300, "warmup_s": 0}}}}"#,
        stay[0], stay[1]
    )
}

#[test]
fn visitors_stand_for_their_stay_and_vanish_where_they_stood() {
    let sc = parse_scenario(Path::new("visits.json"), visits([6.0, 6.0]).as_bytes())
        .unwrap_or_else(|e| panic!("{e}"));
    let out = simulate(&sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    println!("{:?}", out.stats);
    let in_square = |p: [f64; 2]| (p[0] - 10.0).abs() <= 0.75 && (p[1] - 3.0).abs() <= 0.75;
    let mut tracks = out.recording.tracks();
    tracks.retain(|_, t| in_square(t[0].1));
    // About 30 visitors and 50 passers-by in 300 s (Poisson); nobody is stuck, every visitor
    // dwells, and all leave but those still in the street at the end.
    assert!(tracks.len() >= 15, "{} visitors", tracks.len());
    assert_eq!(out.stats.stuck, 0, "{:?}", out.stats);
    assert_eq!(out.stats.dwells as usize, tracks.len(), "{:?}", out.stats);
    assert!(
        out.stats.finished + 6 >= out.stats.spawned,
        "{:?}",
        out.stats
    );
    let dt = out.recording.dt_s;
    let end = tracks.values().map(|t| t[t.len() - 1].0).max().unwrap();
    let mut durations = Vec::new();
    for t in tracks.values() {
        // Inside the square throughout, and barely moving.
        for (_, p) in t {
            assert!(
                (p[0] - 10.0).abs() <= 0.8 && (p[1] - 3.0).abs() <= 0.8,
                "left the square: {t:?}"
            );
        }
        let (a, b) = (t[0].1, t[t.len() - 1].1);
        assert!(
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt() < 0.75,
            "{t:?}"
        );
        if t[t.len() - 1].0 < end {
            durations.push((t.len() - 1) as f64 * dt);
        }
    }
    // Each stay is recorded whole, to a recording step (those still standing at the end are
    // left out). Before a walker with a dwell to do was kept in its destination, every visitor
    // vanished on the step it appeared.
    assert!(durations.len() >= 10, "{durations:?}");
    assert!(
        durations.iter().all(|d| (5.2..=6.8).contains(d)),
        "stays of 6 s recorded as {durations:?}"
    );
}
