//! The stopping behaviour of a flow (`dwell`, `pauses`), validated like the rest of the file:
//! every problem pushed with its field path, the value and what was expected.

use super::ctx::{Ctx, region};
use crate::error::num;
use crate::geometry::Obstacle;
use crate::scenario::spec::{ArrivalWavesSpec, BurstSpec, DwellSpec, PauseSpec, RegionSpec};
use crate::scenario::{ArrivalWaves, Bursts, Dwell, Pauses, Rect, WaveShape};

/// `[min, max]` durations in seconds with 0 < min ≤ max ≤ 3600.
fn durations(c: &mut Ctx, at: &str, d: [f64; 2]) -> bool {
    let ok = d.iter().all(|x| x.is_finite()) && d[0] > 0.0 && d[0] <= d[1] && d[1] <= 3600.0;
    if !ok {
        c.push(
            at,
            format!("[{}, {}]", num(d[0]), num(d[1])),
            "[min, max] in seconds with 0 < min ≤ max ≤ 3600",
        );
    }
    ok
}

fn fraction(c: &mut Ctx, at: &str, p: f64) -> bool {
    let ok = p.is_finite() && (0.0..=1.0).contains(&p);
    if !ok {
        c.push(at, num(p), "a probability 0 ≤ p ≤ 1");
    }
    ok
}

/// Validates a flow's `dwell`. `geometry` is `None` while the bounds are invalid (reported
/// already); its `bool` says whether every obstacle is valid (else the room check is skipped).
pub(super) fn dwell(
    c: &mut Ctx,
    at: &str,
    d: &DwellSpec,
    geometry: Option<(&Rect, &[Obstacle], bool)>,
    radius: f64,
) -> Option<Dwell> {
    let mut ok = fraction(c, &format!("{at}.fraction"), d.fraction);
    ok &= durations(c, &format!("{at}.duration_s"), d.duration_s);
    let spread = c.num(
        &format!("{at}.spread_m"),
        d.spread_m,
        0.75,
        |x| x > 0.0 && x <= 5.0,
        "a half-side in metres, 0 < s ≤ 5",
    );
    ok &= spread.is_finite() && spread > 0.0 && spread <= 5.0;
    if d.spots.is_empty() {
        c.push(
            format!("{at}.spots"),
            "[]",
            "at least one spot [x, y] to stop at",
        );
        ok = false;
    }
    let mut spots = Vec::new();
    for (k, p) in d.spots.iter().enumerate() {
        let at = format!("{at}.spots[{k}]");
        let Some((bounds, obstacles, obstacles_ok)) = geometry else {
            continue;
        };
        if !c.point(&at, *p, Some(bounds)) || !ok {
            ok = false;
            continue;
        }
        // The square around the spot, cut to the bounds, must have room for a body.
        let q = [
            (p[0] - spread).max(bounds.min[0]),
            (p[1] - spread).max(bounds.min[1]),
            (p[0] + spread).min(bounds.max[0]),
            (p[1] + spread).min(bounds.max[1]),
        ];
        let spec = RegionSpec {
            rect: Some(q),
            door: None,
        };
        match region(c, &at, &spec, bounds, obstacles, obstacles_ok, radius) {
            Some(crate::scenario::Region::Rect(r)) => spots.push(r),
            _ => ok = false,
        }
    }
    (ok && geometry.is_some()).then_some(Dwell {
        fraction: d.fraction,
        spots,
        min_s: d.duration_s[0],
        max_s: d.duration_s[1],
    })
}

/// Validates a flow's `pauses`.
pub(super) fn pauses(c: &mut Ctx, at: &str, p: &PauseSpec) -> Option<Pauses> {
    let rate_ok = p.rate_per_min.is_finite() && (0.0..=60.0).contains(&p.rate_per_min);
    if !rate_ok {
        c.push(
            format!("{at}.rate_per_min"),
            num(p.rate_per_min),
            "pauses per minute of walking, 0 ≤ rate ≤ 60",
        );
    }
    let d_ok = durations(c, &format!("{at}.duration_s"), p.duration_s);
    (rate_ok && d_ok).then_some(Pauses {
        rate_per_min: p.rate_per_min,
        min_s: p.duration_s[0],
        max_s: p.duration_s[1],
    })
}

/// Validates a flow's `bursts`.
pub(super) fn bursts(c: &mut Ctx, at: &str, b: &BurstSpec) -> Option<Bursts> {
    let in_range = |m: f64| (1.0..=20.0).contains(&m);
    let size = c.num(
        &format!("{at}.mean_size"),
        Some(b.mean_size),
        1.0,
        in_range,
        "mean arrivals per burst, 1 ≤ m ≤ 20",
    );
    let within = c.num(
        &format!("{at}.within_s"),
        b.within_s,
        5.0,
        |x| x > 0.0 && x <= 60.0,
        "a time in seconds, 0 < t ≤ 60",
    );
    (size.is_finite() && in_range(size)).then_some(Bursts {
        mean_size: size,
        within_s: within,
    })
}

/// Validates the scene's `arrival_waves`; `None` for a spread of 0 or an on-share of 1 (steady
/// rates, the same run as without the key).
pub(super) fn arrival_waves(c: &mut Ctx, at: &str, w: &ArrivalWavesSpec) -> Option<ArrivalWaves> {
    let shape = match (w.sd, w.on_share) {
        (Some(sd), Some(share)) => {
            c.push(
                format!("{at}.on_share"),
                format!("{} beside sd {}", num(share), num(sd)),
                "one shape of waves: sd (log-normal) or on_share (on/off), not both",
            );
            None
        }
        (None, None) => {
            c.push(
                at,
                "no sd and no on_share",
                "one shape of waves: sd (log-normal) or on_share (on/off)",
            );
            None
        }
        (Some(sd), None) => in_range(
            c,
            &format!("{at}.sd"),
            sd,
            0.0..=2.0,
            "the spread of the log arrival rate, 0 ≤ sd ≤ 2",
        )
        .filter(|&sd| sd > 0.0)
        .map(|sd| WaveShape::LogNormal { sd }),
        (None, Some(share)) => in_range(
            c,
            &format!("{at}.on_share"),
            share,
            0.1..=1.0,
            "the share of the time arrivals are on, 0.1 ≤ share ≤ 1",
        )
        .filter(|&share| share < 1.0)
        .map(|on_share| WaveShape::OnOff { on_share }),
    };
    let tau = c.num(
        &format!("{at}.tau_s"),
        w.tau_s,
        10.0,
        |x| (1.0..=600.0).contains(&x),
        "a correlation time in seconds, 1 ≤ τ ≤ 600",
    );
    Some(ArrivalWaves {
        shape: shape?,
        tau_s: tau,
    })
}

/// `x` if it lies in `range` (a problem at `at` otherwise).
fn in_range(
    c: &mut Ctx,
    at: &str,
    x: f64,
    range: std::ops::RangeInclusive<f64>,
    expected: &str,
) -> Option<f64> {
    let x = c.num(at, Some(x), 0.0, |v| range.contains(&v), expected);
    range.contains(&x).then_some(x)
}
