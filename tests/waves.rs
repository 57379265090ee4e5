//! Arrival waves (`arrival_waves`): every flow's rate rises and falls together, the mean rate is
//! kept, the count of people in view varies more, and a spread of 0 (or on/off waves on all the
//! time) simulates exactly as without the key. On/off waves leave the view empty between
//! crowds.

use std::path::Path;

use crowdbench::calibrate::targets_of;
use crowdbench::data::stats::crowd_stats;
use crowdbench::scenario::parse_scenario;
use crowdbench::sim::{SimOutput, simulate};

/// Two flows crossing an open 30 m × 30 m square, west → east and south → north, 10 a minute
/// each for 40 minutes.
fn square(waves: &str) -> String {
    format!(
        r#"{{"name": "square", "seed": 5,
        "bounds": {{"min": [0, 0], "max": [30, 30]}},
        "flows": [
          {{"origin": {{"rect": [0.5, 5, 1.5, 25]}}, "destination": {{"rect": [29, 0, 30, 30]}},
            "rate_per_min": 10, "speed": {{"mean_m_s": 1.3, "std_m_s": 0.1}}}},
          {{"origin": {{"rect": [5, 0.5, 25, 1.5]}}, "destination": {{"rect": [0, 29, 30, 30]}},
            "rate_per_min": 10, "speed": {{"mean_m_s": 1.3, "std_m_s": 0.1}}}}]{waves},
        "simulation": {{"duration_s": 2400, "stuck_after_s": 10}}}}"#
    )
}

fn run(waves: &str) -> SimOutput {
    let sc = parse_scenario(Path::new("square.json"), square(waves).as_bytes())
        .unwrap_or_else(|e| panic!("{e}"));
    simulate(&sc, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"))
}

/// Pearson correlation of the two flows' arrival counts per minute, minutes 1–39 (minute 0
/// also holds everyone in view when the recording starts).
fn arrivals_correlation(o: &SimOutput) -> f64 {
    let mut first = std::collections::BTreeMap::<i64, (f64, f64)>::new();
    for r in &o.recording.rows {
        first.entry(r.ped).or_insert((r.frame as f64, r.x));
    }
    // West → east walkers appear at x < 2; south → north ones at x ≥ 5.
    let minutes = 40;
    let (mut a, mut b) = (vec![0.0; minutes - 1], vec![0.0; minutes - 1]);
    for (frame, x) in first.into_values() {
        let m = ((frame / 10.0) * 0.4 / 60.0) as usize;
        if (1..minutes).contains(&m) {
            let m = m - 1;
            if x < 2.0 { a[m] += 1.0 } else { b[m] += 1.0 }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (ma, mb) = (mean(&a), mean(&b));
    let cov: f64 = a.iter().zip(&b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

#[test]
fn waves_keep_the_rate_and_move_every_flow_together() {
    let steady = run("");
    let waves = run(r#", "arrival_waves": {"sd": 1.0, "tau_s": 60}"#);
    let t = |o: &SimOutput| targets_of(&crowd_stats(std::slice::from_ref(&o.recording)));
    let (a, b) = (t(&steady), t(&waves));
    let (ra, rb) = (arrivals_correlation(&steady), arrivals_correlation(&waves));
    println!(
        "spawned {} vs {}; people per frame {:.2} vs {:.2}; dispersion {:.2} vs {:.2}; \
         flows' arrivals per minute correlated {ra:.2} vs {rb:.2}",
        steady.stats.spawned,
        waves.stats.spawned,
        a.people_per_frame,
        b.people_per_frame,
        a.people_dispersion,
        b.people_dispersion,
    );
    // 800 arrivals expected in 40 minutes either way: steady Poisson ±28 (the band is ±3.5σ);
    // with waves the clock's relative spread is about √(2τ·Σₖ sd^{2k}/(k·k!)/T) ≈ 26 % at
    // sd 1, τ 60 s, T 2400 s, so the band is ±2σ (this seed: 653).
    assert!(
        (700..=900).contains(&steady.stats.spawned),
        "{:?}",
        steady.stats
    );
    assert!(
        (384..=1216).contains(&waves.stats.spawned),
        "{:?}",
        waves.stats
    );
    for o in [&steady, &waves] {
        assert_eq!(o.stats.stuck, 0, "{:?}", o.stats);
    }
    assert!((0.7..1.6).contains(&a.people_dispersion), "{a:?}");
    assert!(
        b.people_dispersion > 2.0 * a.people_dispersion,
        "{a:?} {b:?}"
    );
    // Independent Poisson flows are uncorrelated; waves rise and fall in both at once.
    assert!(ra.abs() < 0.4, "{ra}");
    assert!(rb > 0.5, "{rb}");
}

/// sd 0 is validated to no waves at all (the simulator then runs on its own time, bit for bit as
/// before waves existed: checked on the shipped scenes without waves, whose simulations and CI
/// gates did not move); waves give the same rows on every run.
#[test]
fn no_spread_is_steady_rates_and_waves_are_deterministic() {
    steady_and_deterministic(
        r#", "arrival_waves": {"sd": 0}"#,
        r#", "arrival_waves": {"sd": 0.6}"#,
    );
}

/// `steady` (waves that validate to none) gives the rows of no key at all; `waves` gives the
/// same rows on every run, and other rows than steady arrivals.
fn steady_and_deterministic(steady: &str, waves: &str) {
    let absent = run("");
    assert_eq!(absent.recording.rows, run(steady).recording.rows);
    let b = run(waves);
    assert_eq!(b.recording.rows, run(waves).recording.rows);
    assert_ne!(b.recording.rows, absent.recording.rows);
}

/// The share of the recording's frames (every 0.4 s over the 40 minutes) with nobody in view.
fn empty_share(o: &SimOutput) -> f64 {
    let frames: std::collections::BTreeSet<i64> =
        o.recording.rows.iter().map(|r| r.frame).collect();
    1.0 - frames.len() as f64 / 6000.0
}

#[test]
fn on_off_waves_keep_the_rate_and_empty_the_view_between_crowds() {
    let steady = run("");
    let waves = run(r#", "arrival_waves": {"on_share": 0.4, "tau_s": 30}"#);
    let (es, ew) = (empty_share(&steady), empty_share(&waves));
    let r = arrivals_correlation(&waves);
    println!(
        "spawned {} vs {}; empty frames {es:.3} vs {ew:.3}; flows' arrivals per minute \
         correlated {r:.2}",
        steady.stats.spawned, waves.stats.spawned
    );
    // 800 arrivals expected either way. The on/off clock's relative spread over T is
    // √(2τ(1 − p)/(p·T)) ≈ 19 % at p 0.4, τ 30 s, T 2400 s: the band is ±2σ.
    assert!(
        (496..=1104).contains(&waves.stats.spawned),
        "{:?}",
        waves.stats
    );
    assert_eq!(waves.stats.stuck, 0, "{:?}", waves.stats);
    // 20 arrivals a minute crossing in about 23 s: the steady square is never empty for long.
    // Lulls last τ/p = 75 s on average, 60 % of the time off.
    assert!(es < 0.02, "{es}");
    assert!(ew > 0.25, "{ew}");
    assert!(r > 0.5, "{r}");
}

/// on_share 1 is validated to no waves (the same rows as without the key); on/off waves give
/// the same rows on every run.
#[test]
fn always_on_is_steady_rates_and_on_off_waves_are_deterministic() {
    steady_and_deterministic(
        r#", "arrival_waves": {"on_share": 1}"#,
        r#", "arrival_waves": {"on_share": 0.5}"#,
    );
}

#[test]
fn waves_take_one_shape() {
    let err = |waves: &str| {
        parse_scenario(Path::new("square.json"), square(waves).as_bytes())
            .unwrap_err()
            .to_string()
    };
    let both = err(r#", "arrival_waves": {"sd": 0.5, "on_share": 0.5}"#);
    assert!(
        both.contains("arrival_waves.on_share")
            && both.contains("0.5 beside sd 0.5")
            && both.contains("not both"),
        "{both}"
    );
    let neither = err(r#", "arrival_waves": {"tau_s": 10}"#);
    assert!(
        neither.contains("arrival_waves") && neither.contains("no sd and no on_share"),
        "{neither}"
    );
    let low = err(r#", "arrival_waves": {"on_share": 0.05}"#);
    assert!(
        low.contains("arrival_waves.on_share")
            && low.contains("0.05")
            && low.contains("0.1 ≤ share ≤ 1"),
        "{low}"
    );
}

#[test]
fn bad_waves_name_their_fields() {
    let text = square(r#", "arrival_waves": {"sd": 2.5, "tau_s": 0.5}"#);
    let err = parse_scenario(Path::new("square.json"), text.as_bytes())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("arrival_waves.sd") && err.contains("2.5"),
        "{err}"
    );
    assert!(err.contains("0 ≤ sd ≤ 2"), "{err}");
    assert!(
        err.contains("arrival_waves.tau_s") && err.contains("1 ≤ τ ≤ 600"),
        "{err}"
    );
}
