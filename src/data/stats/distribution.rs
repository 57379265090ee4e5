//! Distributions of samples: their summary, histograms and the Wasserstein-1 distance between
//! two of them.

use serde::{Deserialize, Serialize};

use super::CrowdStats;

/// Summary of one distribution; every field but `n` is `None` for an empty one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub n: usize,
    pub mean: Option<f64>,
    /// Population standard deviation (divides by n).
    pub std: Option<f64>,
    pub min: Option<f64>,
    /// Percentiles by linear interpolation between order statistics (the "type 7" rule:
    /// position q·(n − 1) in the sorted samples).
    pub p5: Option<f64>,
    pub p25: Option<f64>,
    pub p50: Option<f64>,
    pub p75: Option<f64>,
    pub p95: Option<f64>,
    pub max: Option<f64>,
}

impl Summary {
    /// Summarises sorted samples.
    pub fn of_sorted(sorted: &[f64]) -> Summary {
        let n = sorted.len();
        let mean = (n > 0).then(|| sorted.iter().sum::<f64>() / n as f64);
        let std =
            mean.map(|m| (sorted.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n as f64).sqrt());
        let q = |p: f64| quantile_sorted(sorted, p);
        Summary {
            n,
            mean,
            std,
            min: sorted.first().copied(),
            p5: q(0.05),
            p25: q(0.25),
            p50: q(0.5),
            p75: q(0.75),
            p95: q(0.95),
            max: sorted.last().copied(),
        }
    }
}

/// The `q`-quantile of sorted samples, linear interpolation at position q·(n − 1).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let pos = q.clamp(0.0, 1.0) * (n - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let w = pos - lo as f64;
    Some(sorted[lo] * (1.0 - w) + sorted[hi] * w)
}

/// Counts of samples per bin `[edges[k], edges[k + 1])`, plus those below the first edge and at
/// or above the last one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    pub edges: Vec<f64>,
    pub counts: Vec<usize>,
    pub below: usize,
    pub above: usize,
}

impl Histogram {
    /// Share of all samples (including those outside the edges) in each bin.
    pub fn shares(&self) -> Vec<f64> {
        let total = self.counts.iter().sum::<usize>() + self.below + self.above;
        self.counts
            .iter()
            .map(|&c| {
                if total > 0 {
                    c as f64 / total as f64
                } else {
                    0.0
                }
            })
            .collect()
    }
}

/// One statistic: a distribution of samples with its name, unit and rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    /// Stable key (`speed_m_s`, `turn_deg_nn_0.5_0.75`).
    pub name: String,
    pub unit: String,
    /// How each sample is made.
    pub rule: String,
    pub summary: Summary,
    /// The samples, ascending (kept in memory for distances and histograms; not serialised).
    #[serde(skip)]
    pub sorted: Vec<f64>,
}

impl Stat {
    pub(crate) fn new(name: &str, unit: &str, rule: String, mut samples: Vec<f64>) -> Stat {
        samples.retain(|x| x.is_finite());
        samples.sort_by(f64::total_cmp);
        Stat {
            name: name.to_string(),
            unit: unit.to_string(),
            rule,
            summary: Summary::of_sorted(&samples),
            sorted: samples,
        }
    }

    /// The histogram of the samples over `edges` (ascending).
    pub fn histogram(&self, edges: &[f64]) -> Histogram {
        let bins = edges.len().saturating_sub(1);
        let mut counts = vec![0usize; bins];
        let (mut below, mut above) = (0, 0);
        for &x in &self.sorted {
            if bins == 0 || x < edges[0] {
                below += 1;
            } else if x >= edges[bins] {
                above += 1;
            } else {
                // The last edge ≤ x: partition_point over the upper edges.
                let k = edges[1..].partition_point(|&e| e <= x);
                counts[k.min(bins - 1)] += 1;
            }
        }
        Histogram {
            edges: edges.to_vec(),
            counts,
            below,
            above,
        }
    }
}

/// The exact Wasserstein-1 distance between the empirical distributions of two sorted samples:
/// ∫₀¹ |F⁻¹(u) − G⁻¹(u)| du with the step quantile functions (F⁻¹(u) = a[⌈u·n⌉ − 1]). `None`
/// if either is empty.
pub fn wasserstein1(a: &[f64], b: &[f64]) -> Option<f64> {
    let (n, m) = (a.len(), b.len());
    if n == 0 || m == 0 {
        return None;
    }
    // Walk the merged breakpoints i/n and j/m; between two of them both quantiles are constant.
    // Compared as integers (i·m against j·n) so equal breakpoints are exact.
    let (mut i, mut j) = (0usize, 0usize);
    let mut u = 0.0f64;
    let mut total = 0.0f64;
    while i < n && j < m {
        let (ni, nj) = ((i + 1) * m, (j + 1) * n);
        let next = ni.min(nj) as f64 / (n * m) as f64;
        total += (next - u) * (a[i] - b[j]).abs();
        u = next;
        if ni <= nj {
            i += 1;
        }
        if nj <= ni {
            j += 1;
        }
    }
    Some(total)
}

/// The distance between one statistic of two sets of recordings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StatDistance {
    pub name: String,
    pub unit: String,
    pub real: Summary,
    pub other: Summary,
    /// Wasserstein-1 distance between the two sample distributions, in the statistic's unit.
    pub w1: Option<f64>,
    /// `w1` divided by the real distribution's standard deviation (`None` if that is 0).
    pub w1_over_sigma: Option<f64>,
}

/// Per statistic of `real`, the Wasserstein-1 distance to the same statistic of `other` and its
/// ratio to the real spread.
pub fn compare(real: &CrowdStats, other: &CrowdStats) -> Vec<StatDistance> {
    real.stats
        .iter()
        .filter_map(|r| {
            let o = other.get(&r.name)?;
            let w1 = wasserstein1(&r.sorted, &o.sorted);
            let w1_over_sigma = match (w1, r.summary.std) {
                (Some(w), Some(s)) if s > 0.0 => Some(w / s),
                _ => None,
            };
            Some(StatDistance {
                name: r.name.clone(),
                unit: r.unit.clone(),
                real: r.summary.clone(),
                other: o.summary.clone(),
                w1,
                w1_over_sigma,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn w1_of_point_masses_is_their_gap() {
        // δ(0) against δ(3): all mass moves 3.
        assert_eq!(wasserstein1(&[0.0, 0.0], &[3.0]), Some(3.0));
        // {0, 1} against {0, 1, 2} (thirds): quantiles a = 0,0|1 (u < ½ → 0), b = 0|1|2.
        // u ∈ [0, ⅓): 0 vs 0; [⅓, ½): 0 vs 1; [½, ⅔): 1 vs 1; [⅔, 1): 1 vs 2 → ⅙ + ⅓ = ½.
        let w = wasserstein1(&[0.0, 1.0], &[0.0, 1.0, 2.0]).unwrap();
        assert!((w - 0.5).abs() < 1e-12, "{w}");
        // A shifted sample: W1 = the shift.
        let a = [0.1, 0.5, 0.7, 2.0];
        let b: Vec<f64> = a.iter().map(|x| x + 0.25).collect();
        assert!((wasserstein1(&a, &b).unwrap() - 0.25).abs() < 1e-12);
        // Symmetric, zero to itself, None for empty.
        assert_eq!(wasserstein1(&a, &a), Some(0.0));
        assert_eq!(
            wasserstein1(&[0.0, 1.0], &[0.0, 1.0, 2.0]),
            wasserstein1(&[0.0, 1.0, 2.0], &[0.0, 1.0])
        );
        assert_eq!(wasserstein1(&[], &a), None);
    }

    #[test]
    fn histogram_bins_and_overflow() {
        let s = Stat::new(
            "x",
            "m",
            String::new(),
            vec![-1.0, 0.0, 0.5, 1.0, 1.5, 2.0, 9.0],
        );
        let h = s.histogram(&[0.0, 1.0, 2.0]);
        assert_eq!(h.counts, vec![2, 2]);
        assert_eq!((h.below, h.above), (1, 2));
        assert!((h.shares()[0] - 2.0 / 7.0).abs() < 1e-12);
    }

    #[test]
    fn quantiles_interpolate() {
        let s = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile_sorted(&s, 0.5), Some(3.0));
        assert_eq!(quantile_sorted(&s, 0.25), Some(2.0));
        assert_eq!(quantile_sorted(&s, 0.1), Some(1.4));
        assert_eq!(quantile_sorted(&[], 0.5), None);
    }
}
