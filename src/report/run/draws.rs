//! The transfer over several draws of the synthetic crowd (`bench run --seeds N`): the typed
//! section of `report.json` ([`Draw`], [`DrawSpread`]) and its markdown.
//!
//! One simulated crowd is one sample of the scenario. On the shipped hotel_like, H-H-O trained
//! on the synthetic hour scored 0.24–0.46 m ADE on the real test set over seeds 7–11, against
//! constant velocity's 0.32 m: a transfer claim made from one draw can go either way. So the
//! report gives every draw's figures, their median and range, and in how many draws a model
//! trained on the synthetic crowd beats constant velocity on the same test set.

use serde::{Deserialize, Serialize};

use super::{RunReport, Side};

/// One draw: the scenario at one seed, its test set, its runs and every model's scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Draw {
    pub seed: u64,
    /// The draw's scenario name (`<name>_seed<S>`; the scenario's own name at its own seed).
    pub scenario: String,
    /// Its synthetic dataset directory.
    pub dataset: String,
    pub test_windows: usize,
    pub test_agents: usize,
    /// SHA-256 of its test set (recordings, protocol, kept windows).
    pub test_digest: String,
    /// The learned models trained on this draw (tested on its test set and on the real one) and
    /// the baselines (on both).
    pub cells: Vec<DrawCell>,
    pub runs: Vec<DrawRun>,
}

/// One model's deterministic scores on one test set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrawCell {
    pub model: String,
    /// `synthetic` (this draw) for a learned model; absent for a baseline.
    pub trained_on: Option<Side>,
    pub test: Side,
    pub ade_m: Option<f64>,
    pub fde_m: Option<f64>,
    pub obstacle_col_pct: Option<f64>,
}

impl DrawCell {
    /// The cell of a score row (its model, ADE, FDE and obstacle rate).
    pub fn of(trained_on: Option<Side>, test: Side, row: &crate::eval::ScoreRow) -> DrawCell {
        DrawCell {
            model: row.model.clone(),
            trained_on,
            test,
            ade_m: row.ade_m,
            fde_m: row.fde_m,
            obstacle_col_pct: row.obstacle_col_pct,
        }
    }
}

/// A learned model's training run on one draw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrawRun {
    pub model: String,
    pub dir: String,
    pub weights_sha256: String,
    pub training_revision: u64,
    pub epochs_done: usize,
    pub best_epoch: Option<usize>,
    pub best_val_ade_m: Option<f64>,
    /// Training windows per epoch: each draw's own count, the preset's raised to the real run's
    /// agents where the draw's windows hold fewer ([`crate::pipeline::budget`]). `None`: every
    /// training window (the `paper` preset), as also read from reports written before it was
    /// recorded.
    #[serde(default)]
    pub train_windows_per_epoch: Option<usize>,
}

/// One (model, training side, test side) over the draws.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrawSpread {
    pub model: String,
    pub trained_on: Option<Side>,
    pub test: Side,
    /// Deterministic ADE per draw, in the order of `draws`.
    pub ade_m: Vec<Option<f64>>,
    pub median_ade_m: Option<f64>,
    pub min_ade_m: Option<f64>,
    pub max_ade_m: Option<f64>,
    /// For a learned model: the draws in which its ADE is below constant velocity's on the same
    /// test set (absent when `cvm` was not run).
    pub below_cvm: Option<usize>,
}

/// The median of `v` (the mean of the two middle values for an even count).
pub fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    Some(if n % 2 == 1 {
        s[n / 2]
    } else {
        (s[n / 2 - 1] + s[n / 2]) / 2.0
    })
}

fn ade(d: &Draw, model: &str, trained_on: Option<Side>, test: Side) -> Option<f64> {
    d.cells
        .iter()
        .find(|c| c.model == model && c.trained_on == trained_on && c.test == test)
        .and_then(|c| c.ade_m)
}

/// The spreads of every model over `draws`: each learned model trained on the synthetic crowd,
/// on both test sets; each baseline on the synthetic test sets (its real figure is one number).
/// None with fewer than two draws.
pub fn spreads(draws: &[Draw], models: &[(String, bool)]) -> Vec<DrawSpread> {
    let mut out = Vec::new();
    if draws.len() < 2 {
        return out;
    }
    let has_cvm = models.iter().any(|(m, _)| m == "cvm");
    for (model, learned) in models {
        let trained_on = learned.then_some(Side::Synthetic);
        let tests: &[Side] = if *learned {
            &Side::BOTH
        } else {
            &[Side::Synthetic]
        };
        for &test in tests {
            let values: Vec<Option<f64>> = draws
                .iter()
                .map(|d| ade(d, model, trained_on, test))
                .collect();
            let present: Vec<f64> = values.iter().flatten().copied().collect();
            let below_cvm = (*learned && has_cvm).then(|| {
                draws
                    .iter()
                    .zip(&values)
                    .filter(|(d, v)| v.zip(ade(d, "cvm", None, test)).is_some_and(|(v, c)| v < c))
                    .count()
            });
            out.push(DrawSpread {
                model: model.clone(),
                trained_on,
                test,
                ade_m: values,
                median_ade_m: median(&present),
                min_ade_m: present.iter().copied().reduce(f64::min),
                max_ade_m: present.iter().copied().reduce(f64::max),
                below_cvm,
            });
        }
    }
    out
}

fn f2(v: Option<f64>) -> String {
    v.map_or_else(|| "–".into(), |v| format!("{v:.2}"))
}

/// The summary lines of the draws (one per learned model, on the real test set).
pub fn summary_lines(r: &RunReport) -> Vec<String> {
    let n = r.draws.len();
    if n < 2 {
        return Vec::new();
    }
    r.draw_spreads
        .iter()
        .filter(|s| s.trained_on == Some(Side::Synthetic) && s.test == Side::Real)
        .map(|s| {
            let cvm = r
                .draws
                .first()
                .and_then(|d| ade(d, "cvm", None, Side::Real));
            format!(
                "Over {n} draws of the synthetic crowd, {} trained on it scores a median {} m ADE on the real test set (range {}–{}){}.",
                s.model,
                f2(s.median_ade_m),
                f2(s.min_ade_m),
                f2(s.max_ade_m),
                match (s.below_cvm, cvm) {
                    (Some(k), Some(c)) => format!(", below constant velocity's {c:.2} m in {k} of {n}"),
                    _ => String::new(),
                }
            )
        })
        .collect()
}

/// The `## Over N draws` section (empty when the report has one draw).
pub fn section(r: &RunReport) -> String {
    if r.draws.len() < 2 {
        return String::new();
    }
    let n = r.draws.len();
    let seeds: Vec<String> = r.draws.iter().map(|d| d.seed.to_string()).collect();
    let others: Vec<String> = r.draws[1..]
        .iter()
        .map(|d| format!("`{}`", d.dataset))
        .collect();
    let mut s = format!(
        "## Over {n} draws of the synthetic crowd\n\nThe scenario simulated at seeds {} (seed {}: the crowd above; the others in {}). Every learned model is trained on each draw's train/val parts and tested on the real test set and on that draw's own test set; the real-trained runs are those above, and the real test set is the same for every draw. Deterministic ADE in metres; \"below CVM\": the draws in which the model's ADE is below constant velocity's on the same test set.\n\n",
        seeds.join(", "),
        r.draws[0].seed,
        others.join(", ")
    );
    s += "| model | trained on | tested on |";
    for d in &r.draws {
        s += &format!(" seed {} |", d.seed);
    }
    s += " median | range | below CVM |\n|---|---|---|";
    s += &"---|".repeat(n + 3);
    s += "\n";
    for sp in &r.draw_spreads {
        s += &format!(
            "| {}{} | {} | {} |",
            sp.model,
            if r.is_quick() { " (quick)" } else { "" },
            sp.trained_on.map_or("– (baseline)", Side::name),
            sp.test.name()
        );
        for v in &sp.ade_m {
            s += &format!(" {} |", f2(*v));
        }
        s += &format!(
            " {} | {}–{} | {} |\n",
            f2(sp.median_ade_m),
            f2(sp.min_ade_m),
            f2(sp.max_ade_m),
            sp.below_cvm
                .map_or_else(|| "–".into(), |k| format!("{k} of {n}"))
        );
    }
    let reference: Vec<String> = r
        .transfer
        .iter()
        .filter_map(|t| {
            let real = if t.learned {
                t.cells[1][1]
            } else {
                t.cells[0][1]
            };
            real.ade_m.map(|a| {
                if t.learned {
                    format!("{} trained on real {a:.2}", t.model)
                } else {
                    format!("{} {a:.2}", t.model)
                }
            })
        })
        .collect();
    if !reference.is_empty() {
        s += &format!(
            "\nOn the real test set, for reference: {} m.\n",
            reference.join(", ")
        );
    }
    s += &budget_line(&r.draws);
    s += "\nEvery draw's test set, cells and runs (weights digests included) are in `report.json` (`draws`).\n";
    s
}

/// The training windows per epoch of every draw's runs: one number per draw when its models
/// share it, else per model. Each draw has its own count, as the epoch is raised to the real
/// run's agents from that draw's windows, so the preset line's synthetic figure is seed 7's.
fn budget_line(draws: &[Draw]) -> String {
    let count = |x: &DrawRun| super::runs::windows_text(x.train_windows_per_epoch);
    let per_draw: Vec<String> = draws
        .iter()
        .filter(|d| !d.runs.is_empty())
        .map(|d| {
            let first = d.runs[0].train_windows_per_epoch;
            if d.runs.iter().all(|x| x.train_windows_per_epoch == first) {
                format!("seed {} {}", d.seed, count(&d.runs[0]))
            } else {
                let each: Vec<String> = d
                    .runs
                    .iter()
                    .map(|x| format!("{} {}", x.model, count(x)))
                    .collect();
                format!("seed {} {}", d.seed, each.join(", "))
            }
        })
        .collect();
    if per_draw.is_empty() {
        return String::new();
    }
    format!(
        "\nTraining windows per epoch on each draw (the preset's, raised to the real run's agents where a draw's windows hold fewer): {}.\n",
        per_draw.join("; ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draw(seed: u64, hho_real: f64, cvm_real: f64) -> Draw {
        let cell = |model: &str, trained_on, test, ade: f64| DrawCell {
            model: model.into(),
            trained_on,
            test,
            ade_m: Some(ade),
            fde_m: None,
            obstacle_col_pct: None,
        };
        Draw {
            seed,
            scenario: format!("s_seed{seed}"),
            dataset: String::new(),
            test_windows: 1,
            test_agents: 1,
            test_digest: String::new(),
            cells: vec![
                cell("hho", Some(Side::Synthetic), Side::Real, hho_real),
                cell("hho", Some(Side::Synthetic), Side::Synthetic, 0.5),
                cell("cvm", None, Side::Real, cvm_real),
                cell("cvm", None, Side::Synthetic, 0.4),
            ],
            runs: Vec::new(),
        }
    }

    #[test]
    fn the_budget_line_gives_each_draws_windows_per_epoch() {
        let run = |model: &str, w: Option<usize>| DrawRun {
            model: model.into(),
            dir: String::new(),
            weights_sha256: String::new(),
            training_revision: 1,
            epochs_done: 4,
            best_epoch: Some(4),
            best_val_ade_m: None,
            train_windows_per_epoch: w,
        };
        let mut a = draw(7, 0.3, 0.3);
        a.runs = vec![run("hh", Some(4960)), run("hho", Some(4960))];
        let mut b = draw(8, 0.3, 0.3);
        b.runs = vec![run("hh", Some(5235)), run("hho", None)];
        let line = budget_line(&[a.clone(), b]);
        assert!(
            line.contains("seed 7 4960; seed 8 hh 5235, hho all."),
            "{line}"
        );
        // No runs (baselines only): no line.
        a.runs.clear();
        assert_eq!(budget_line(&[a]), "");
    }

    #[test]
    fn spreads_give_the_median_range_and_draws_below_cvm() {
        let draws = [
            draw(7, 0.46, 0.32),
            draw(8, 0.26, 0.32),
            draw(9, 0.24, 0.32),
        ];
        let models = [("hho".to_string(), true), ("cvm".to_string(), false)];
        let s = spreads(&draws, &models);
        // hho on both test sets, cvm on the synthetic ones.
        assert_eq!(s.len(), 3);
        let real = s
            .iter()
            .find(|x| x.model == "hho" && x.test == Side::Real)
            .unwrap();
        assert_eq!(real.median_ade_m, Some(0.26));
        assert_eq!((real.min_ade_m, real.max_ade_m), (Some(0.24), Some(0.46)));
        assert_eq!(real.below_cvm, Some(2));
        let syn = s.iter().find(|x| x.model == "cvm").unwrap();
        assert_eq!(syn.below_cvm, None);
        assert_eq!(median(&[0.3, 0.1, 0.2, 0.4]), Some(0.25));
        assert_eq!(median(&[]), None);
        // One draw: nothing to spread.
        assert!(spreads(&draws[..1], &models).is_empty());
    }
}
