//! The overlap bound (`social_force.separate_bodies`): the N = 1000 plaza, whose soft rapier
//! contacts let bodies sink 0.1 m into each other, keeps every pair within 2 cm of touching,
//! and at most 1 % of its recorded samples (the target) have a neighbour closer than
//! the 0.4 m of two touching bodies.

use std::path::PathBuf;

use crowdbench::scenario::parse_scenario;
use crowdbench::sim::simulate;

fn plaza_n1000(separate: bool) -> crowdbench::sim::SimOutput {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/stress/plaza_n1000.json");
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).expect("read")).expect("json");
    v["social_force"]["separate_bodies"] = serde_json::json!(separate);
    let bytes = serde_json::to_vec(&v).expect("bytes");
    let sc = parse_scenario(&path, &bytes).unwrap_or_else(|e| panic!("{e}"));
    simulate(&sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn separated_bodies_do_not_interpenetrate_in_the_densest_plaza() {
    let soft = plaza_n1000(false);
    let hard = plaza_n1000(true);
    // Without the bound the contacts give way (the figure the issue quotes, −0.10 m) …
    let gap = |o: &crowdbench::sim::SimOutput| o.stats.min_pair_gap_m.expect("pairs met");
    assert!(gap(&soft) < -0.05, "{}", gap(&soft));
    // … with it no pair is more than 2 cm inside touching, and nobody enters an obstacle.
    assert!(gap(&hard) >= -0.02, "{}", gap(&hard));
    assert_eq!(hard.stats.obstacle_penetrations, 0);
    assert_eq!(hard.stats.pairwise_overlaps, 0);
    // What the recording shows: the share of samples whose nearest neighbour is closer than
    // 0.4 m (every plaza walker has r 0.2 m). Measured: 7.34 % soft; with the bound 2.35 %
    // when it separated pairs to exactly touching, 0.00 % with its 1 mm skin.
    let (soft_share, hard_share) = (share_closer_than(&soft, 0.4), share_closer_than(&hard, 0.4));
    assert!(soft_share > 0.03, "{soft_share}");
    assert!(hard_share <= 0.01, "{hard_share}");
}

/// The share of recorded samples with another pedestrian closer than `d_m` in the same frame.
fn share_closer_than(o: &crowdbench::sim::SimOutput, d_m: f64) -> f64 {
    let rec = &o.recording;
    let (mut samples, mut close) = (0usize, 0usize);
    for (_, range) in rec.frame_ranges() {
        let rows = &rec.rows[range];
        for a in rows {
            samples += 1;
            let near = rows
                .iter()
                .any(|b| b.ped != a.ped && (a.x - b.x).hypot(a.y - b.y) < d_m);
            close += near as usize;
        }
    }
    close as f64 / samples.max(1) as f64
}
