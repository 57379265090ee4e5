//! The non-learned baselines: constant velocity and a linear least-squares fit.

use crate::data::WindowPrediction;
use crate::data::{Protocol, Window};
use crate::geometry::Point;

/// Constant velocity: the last observed step, repeated `pred` times.
pub fn constant_velocity(observed: &[Point], pred: usize) -> Vec<Point> {
    let n = observed.len();
    let last = observed[n - 1];
    let v = if n >= 2 {
        [last[0] - observed[n - 2][0], last[1] - observed[n - 2][1]]
    } else {
        [0.0, 0.0]
    };
    (1..=pred)
        .map(|k| [last[0] + k as f64 * v[0], last[1] + k as f64 * v[1]])
        .collect()
}

/// Linear: an ordinary least-squares line `p(t) = a + b t` fitted to the observed positions
/// (t = 0 … obs−1, one fit per axis), extrapolated to t = obs … obs+pred−1.
pub fn linear_fit(observed: &[Point], pred: usize) -> Vec<Point> {
    let n = observed.len() as f64;
    if observed.len() < 2 {
        return vec![observed[0]; pred];
    }
    let t_mean = (n - 1.0) / 2.0;
    let stt: f64 = (0..observed.len())
        .map(|t| (t as f64 - t_mean).powi(2))
        .sum();
    let mut coef = [[0.0; 2]; 2]; // [axis] = [a, b]
    for axis in 0..2 {
        let m = observed.iter().map(|p| p[axis]).sum::<f64>() / n;
        let sty: f64 = observed
            .iter()
            .enumerate()
            .map(|(t, p)| (t as f64 - t_mean) * (p[axis] - m))
            .sum();
        let b = sty / stt;
        coef[axis] = [m - b * t_mean, b];
    }
    (0..pred)
        .map(|k| {
            let t = (observed.len() + k) as f64;
            [coef[0][0] + coef[0][1] * t, coef[1][0] + coef[1][1] * t]
        })
        .collect()
}

/// A baseline applied to every agent of a window.
pub fn predict_window(
    window: &Window,
    protocol: &Protocol,
    f: fn(&[Point], usize) -> Vec<Point>,
) -> WindowPrediction {
    WindowPrediction {
        mean: window
            .agents
            .iter()
            .map(|a| f(a.observed(protocol), protocol.pred))
            .collect(),
        samples: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_extrapolates_a_line_exactly() {
        let obs: Vec<Point> = (0..8)
            .map(|t| [1.0 + 0.5 * t as f64, -2.0 * t as f64])
            .collect();
        let p = linear_fit(&obs, 12);
        assert!((p[0][0] - 5.0).abs() < 1e-12 && (p[0][1] + 16.0).abs() < 1e-12);
        assert!((p[11][0] - 10.5).abs() < 1e-12);
    }

    #[test]
    fn cvm_repeats_last_step() {
        let obs = [[0.0, 0.0], [5.0, 5.0], [6.0, 5.0]];
        assert_eq!(constant_velocity(&obs, 2), vec![[7.0, 5.0], [8.0, 5.0]]);
    }
}
