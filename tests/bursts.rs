//! Bursty arrivals (`flows[].bursts`): the same mean arrival rate, more variation in the number
//! of people in view, and a flow without bursts simulates exactly as before.

use std::path::Path;

use crowdbench::calibrate::targets_of;
use crowdbench::data::stats::crowd_stats;
use crowdbench::scenario::parse_scenario;
use crowdbench::sim::{SimOutput, simulate};

/// Walkers crossing an open 30 m × 12 m street from west to east, 20 a minute for 20 minutes.
fn street(bursts: &str) -> String {
    format!(
        r#"{{"name": "street", "seed": 11,
        "bounds": {{"min": [0, 0], "max": [30, 12]}},
        "flows": [{{"origin": {{"rect": [0.5, 2, 1.5, 10]}}, "destination": {{"rect": [29, 0, 30, 12]}},
                   "rate_per_min": 20, "speed": {{"mean_m_s": 1.3, "std_m_s": 0.1}}{bursts}}}],
        "simulation": {{"duration_s": 1200, "stuck_after_s": 10}}}}"#
    )
}

fn run(bursts: &str) -> SimOutput {
    let sc = parse_scenario(Path::new("street.json"), street(bursts).as_bytes())
        .unwrap_or_else(|e| panic!("{e}"));
    simulate(&sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn bursts_keep_the_rate_and_raise_the_variation_in_view() {
    let plain = run("");
    let bursty = run(r#", "bursts": {"mean_size": 3, "within_s": 4}"#);
    let t = |o: &SimOutput| targets_of(&crowd_stats(std::slice::from_ref(&o.recording)));
    let (a, b) = (t(&plain), t(&bursty));
    println!(
        "spawned {} vs {}; people per frame {:.2} vs {:.2}; dispersion {:.2} vs {:.2}",
        plain.stats.spawned,
        bursty.stats.spawned,
        a.people_per_frame,
        b.people_per_frame,
        a.people_dispersion,
        b.people_dispersion
    );
    // 400 arrivals expected in 20 minutes either way (Poisson spread ±20, bursts more).
    for o in [&plain, &bursty] {
        assert!((320..=480).contains(&o.stats.spawned), "{:?}", o.stats);
        assert_eq!(o.stats.stuck, 0, "{:?}", o.stats);
    }
    // Lone Poisson walkers: a count of about Poisson spread. Geometric bursts of mean 3
    // (E[size²]/E[size] = 5) spread it far more.
    assert!((0.7..1.4).contains(&a.people_dispersion), "{a:?}");
    assert!(
        b.people_dispersion > 2.0 * a.people_dispersion,
        "{a:?} {b:?}"
    );
}

#[test]
fn bursts_of_one_are_plain_poisson_arrivals() {
    let absent = run("");
    let one = run(r#", "bursts": {"mean_size": 1}"#);
    assert_eq!(absent.recording.rows, one.recording.rows);
    let b = run(r#", "bursts": {"mean_size": 2.5}"#);
    assert_eq!(
        b.recording.rows,
        run(r#", "bursts": {"mean_size": 2.5}"#).recording.rows
    );
    assert_ne!(b.recording.rows, absent.recording.rows);
}

#[test]
fn a_bad_burst_names_its_field() {
    let text = street(r#", "bursts": {"mean_size": 0.5, "within_s": -1}"#);
    let err = parse_scenario(Path::new("street.json"), text.as_bytes())
        .unwrap_err()
        .to_string();
    assert!(err.contains("flows[0].bursts.mean_size"), "{err}");
    assert!(err.contains("flows[0].bursts.within_s"), "{err}");
    assert!(err.contains("0.5") && err.contains("1 ≤ m ≤ 20"), "{err}");
}
