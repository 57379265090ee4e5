//! `bench table`: the paper's Table 1 for our runs. Trains what is missing (leave-one-scene-out,
//! one run per model and scene), evaluates every model on every scene's test split under the
//! three protocols, and writes Markdown and JSON.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use super::eval::{BEST_OF, PAPER_SAMPLES, open_learned, predict_any, protocol_json};
use super::train::{run_dir, train_scene};
use crate::data::{Dataset, Part, Recording, Window, windows_of};
use crate::eval::{MetricConfig, ScoreRow, average_row, score};
use crate::model::ModelName;
use crate::train::checkpoint::{read_json, resolve};
use crate::train::{Preset, TrainConfig, TrainState};

#[derive(Debug, Args)]
pub struct TableArgs {
    /// Dataset name under datasets/ or a dataset directory.
    #[arg(long, default_value = "eth_ucy")]
    pub dataset: String,
    /// Models, comma-separated.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "srnn,social_attention,hh,hho,cvm,linear"
    )]
    pub models: Vec<ModelName>,
    /// Scenes, comma-separated (default: all of the dataset).
    #[arg(long, value_delimiter = ',')]
    pub scenes: Option<Vec<String>>,
    /// Training preset of the learned models.
    #[arg(long, value_enum, default_value = "default")]
    pub preset: Preset,
    /// Where the runs live (`<runs>/<dataset>/<scene>/<model>_<preset>`); finished runs are
    /// reused, unfinished ones resumed.
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    /// Output directory (default: reports/table_<dataset>_<preset>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seed of the sampled rollouts.
    #[arg(long, default_value_t = 0)]
    pub sample_seed: u64,
    /// (model, scene) jobs run side by side (0: the machine's available parallelism). burn's CPU
    /// backend computes on one thread, so on 2 cores two jobs at once halve the time; the
    /// numbers do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
}

/// The paper's scene order where the dataset has those scenes, then the rest sorted.
fn ordered(mut scenes: Vec<String>) -> Vec<String> {
    let paper = ["eth", "hotel", "zara1", "zara2", "univ"];
    scenes.sort_by_key(|s| {
        (
            paper.iter().position(|p| p == s).unwrap_or(paper.len()),
            s.clone(),
        )
    });
    scenes
}

fn cell(a: Option<f64>, f: Option<f64>) -> String {
    match (a, f) {
        (Some(a), Some(f)) => format!("{a:.2}/{f:.2}"),
        _ => "–".into(),
    }
}

/// The Markdown document: one table per protocol, rows = models, columns = scenes + average.
pub fn markdown(rows: &[ScoreRow], scenes: &[String], models: &[ModelName], title: &str) -> String {
    let find = |m: ModelName, s: &str| rows.iter().find(|r| r.model == m.name() && r.scene == s);
    let mut cols: Vec<String> = scenes.to_vec();
    if scenes.len() > 1 {
        cols.push("average".into());
    }
    let mut out =
        format!("# {title}\n\nADE/FDE in metres, test split of each leave-one-scene-out split.\n");
    type Pick = fn(&ScoreRow) -> (Option<f64>, Option<f64>);
    let protocols: [(&str, Pick); 3] = [
        ("Deterministic (the mean fed back)", |r| (r.ade_m, r.fde_m)),
        (
            "Paper protocol (mean over 30 sampled rollouts; baselines: deterministic)",
            |r| {
                (
                    r.extra.get("paper_ade_m").copied().flatten().or(r.ade_m),
                    r.extra.get("paper_fde_m").copied().flatten().or(r.fde_m),
                )
            },
        ),
        ("Best-of-20 per agent (learned models only)", |r| {
            (r.min_ade_m, r.min_fde_m)
        }),
    ];
    for (name, pick) in protocols {
        out += &format!(
            "\n## {name}\n\n| Method | {} |\n|---|{}\n",
            cols.join(" | "),
            "---|".repeat(cols.len())
        );
        for &m in models {
            let cells: Vec<String> = cols
                .iter()
                .map(|s| {
                    find(m, s)
                        .map(|r| {
                            let (a, f) = pick(r);
                            cell(a, f)
                        })
                        .unwrap_or_else(|| "–".into())
                })
                .collect();
            out += &format!("| {} | {} |\n", m.name(), cells.join(" | "));
        }
    }
    out += "\n## Collisions (deterministic prediction; % of agents)\n\n| Method | scene | Col-I | Col-II | obstacle | GT obstacle |\n|---|---|---|---|---|---|\n";
    let f = |v: Option<f64>| v.map(|x| format!("{x:.2}")).unwrap_or_else(|| "–".into());
    for &m in models {
        for s in &cols {
            if let Some(r) = find(m, s) {
                out += &format!(
                    "| {} | {} | {} | {} | {} | {} |\n",
                    m.name(),
                    s,
                    f(r.col_pred_pct),
                    f(r.col_gt_pct),
                    f(r.obstacle_col_pct),
                    f(r.gt_obstacle_col_pct)
                );
            }
        }
    }
    out += "\n## The paper's Table 1 (30 sampled rollouts), for comparison\n\n| Method | ETH | HOTEL | ZARA1 | ZARA2 | UNIV | AVG |\n|---|---|---|---|---|---|---|\n\
| Structural-RNN | 2.72/4.60 | 0.85/1.35 | 1.05/2.20 | 1.60/3.50 | 1.45/3.00 | 1.53/2.93 |\n\
| Social Attention | 3.60/4.70 | 0.79/1.44 | 1.30/2.66 | 0.95/2.05 | 1.00/2.14 | 1.53/3.52 |\n\
| H-H | 1.19/2.00 | 0.39/0.96 | 0.55/1.56 | 0.58/1.50 | 0.74/1.89 | 0.69/1.58 |\n\
| H-H-O | 1.24/2.35 | 0.48/0.80 | 0.51/1.15 | 0.56/1.13 | 0.69/1.45 | 0.70/1.38 |\n\
| Social-STGCNN best-of-20 (its paper; average only quoted here) | | | | | | 0.44/0.75 |\n";
    out
}

/// What one (model, scene) job produced.
struct JobResult {
    row: ScoreRow,
    timing: serde_json::Value,
}

/// A scene's test recordings and their windows, loaded once for all the jobs on that scene.
struct TestPart {
    recs: Vec<Recording>,
    windows: Vec<Window>,
}

/// Trains (if missing) and evaluates one model on one scene.
fn run_job(
    a: &TableArgs,
    ds: &Dataset,
    cfg: &MetricConfig,
    model: ModelName,
    scene: &str,
    test: &TestPart,
    quiet: bool,
) -> anyhow::Result<JobResult> {
    let mut train_s = None;
    let mut windows_per_s = None;
    let learned = if model.is_learned() {
        let dir = run_dir(&a.runs, &ds.card.name, scene, model, a.preset);
        let finished = resolve(&dir, "last")
            .and_then(|d| read_json::<TrainState>(&d.join("state.json")).ok())
            .is_some_and(|s| s.finished.is_some());
        if !finished {
            let tcfg = TrainConfig::preset(a.preset, model)?;
            let t0 = Instant::now();
            let o = train_scene(
                ds,
                scene,
                &tcfg,
                &dir,
                dir.join("run.json").is_file(),
                !quiet,
            )?;
            train_s = Some(t0.elapsed().as_secs_f64());
            windows_per_s = o.windows_per_s;
        }
        open_learned(model, Some(&dir))?
    } else {
        None
    };
    let t0 = Instant::now();
    let TestPart { recs, windows } = test;
    // Side by side with other jobs, each job predicts on one thread.
    let threads = if quiet { 1 } else { 0 };
    let (preds, extra) = predict_any(
        model,
        learned.as_ref(),
        recs,
        windows,
        &cfg.protocol,
        a.sample_seed,
        threads,
    )
    .with_context(|| format!("evaluating {} on {scene}", model.name()))?;
    let tally = score(recs, windows, &preds, cfg);
    let mut row = tally.row(&ds.card.name, scene, Part::Test.name(), model.name());
    row.extra.extend(extra);
    let eval_s = t0.elapsed().as_secs_f64();
    eprintln!(
        "{} {scene}: ADE/FDE {} (eval {eval_s:.1} s)",
        model.name(),
        cell(row.ade_m, row.fde_m)
    );
    Ok(JobResult {
        row,
        timing: json!({
            "model": model.name(), "scene": scene,
            "train_s": train_s, "train_windows_per_s": windows_per_s, "eval_s": eval_s,
        }),
    })
}

/// Runs `jobs` (model, scene) on `workers` threads, longest first: learned models before the
/// baselines, scenes with the most padded agent pairs in their test windows first (their sampled
/// rollouts dominate the time). Results come back in job order.
fn run_jobs(
    a: &TableArgs,
    ds: &Dataset,
    cfg: &MetricConfig,
    jobs: &[(ModelName, String)],
    workers: usize,
) -> anyhow::Result<Vec<JobResult>> {
    let mut tests: BTreeMap<&str, TestPart> = BTreeMap::new();
    for (_, scene) in jobs {
        if !tests.contains_key(scene.as_str()) {
            let recs = ds.load(scene, Part::Test)?;
            let windows = windows_of(&recs, &cfg.protocol);
            tests.insert(scene, TestPart { recs, windows });
        }
    }
    let cost: BTreeMap<&str, usize> = tests
        .iter()
        .map(|(&scene, t)| {
            let pairs = t.windows.iter().map(|w| w.agents.len().pow(2)).sum();
            (scene, pairs)
        })
        .collect();
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by_key(|&i| {
        let (m, s) = &jobs[i];
        (!m.is_learned(), std::cmp::Reverse(cost[s.as_str()]), i)
    });
    let quiet = workers > 1;
    let slots = crate::parallel::run_queue(jobs.len(), &order, vec![(); workers], |_, i| {
        let (model, scene) = &jobs[i];
        run_job(a, ds, cfg, *model, scene, &tests[scene.as_str()], quiet)
    });
    crate::parallel::into_results(slots, |i| {
        anyhow::anyhow!(
            "table job {} on {} did not run",
            jobs[i].0.name(),
            jobs[i].1
        )
    })
}

pub fn run(a: TableArgs) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let ds = Dataset::open(&a.dataset)?;
    let scenes = match &a.scenes {
        Some(s) => {
            for x in s {
                ds.scene(x)?;
            }
            ordered(s.clone())
        }
        None => ordered(ds.scenes()),
    };
    let cfg = MetricConfig::default();
    let jobs: Vec<(ModelName, String)> = a
        .models
        .iter()
        .flat_map(|&m| scenes.iter().map(move |s| (m, s.clone())))
        .collect();
    let workers = crate::parallel::worker_count(a.jobs, jobs.len());
    let results = run_jobs(&a, &ds, &cfg, &jobs, workers)?;
    let mut rows: Vec<ScoreRow> = Vec::new();
    let mut timing: Vec<serde_json::Value> = Vec::new();
    let mut results = results.into_iter();
    for _ in &a.models {
        let mut model_rows = Vec::new();
        for _ in &scenes {
            if let Some(r) = results.next() {
                timing.push(r.timing);
                model_rows.push(r.row);
            }
        }
        if model_rows.len() > 1 {
            let refs: Vec<&ScoreRow> = model_rows.iter().collect();
            let avg = average_row(&refs);
            model_rows.push(avg);
        }
        rows.extend(model_rows);
    }
    print!("{}", super::table::format_rows(&rows));
    let out = a.out.clone().unwrap_or_else(|| {
        PathBuf::from("reports").join(format!("table_{}_{}", ds.card.name, a.preset.name()))
    });
    let title = format!(
        "Table 1, our runs: {} (preset `{}`)",
        ds.card.name,
        a.preset.name()
    );
    let md = markdown(&rows, &scenes, &a.models, &title);
    let mut presets = BTreeMap::new();
    for &m in &a.models {
        if m.is_learned() {
            presets.insert(m.name(), TrainConfig::preset(a.preset, m)?);
        }
    }
    let doc = json!({
        "crowdbench_version": crate::VERSION,
        "protocol": protocol_json(&cfg, ds.card.format.dt_s),
        "sampling": {
            "paper_samples": PAPER_SAMPLES,
            "paper_rule": "paper_ade_m / paper_fde_m: per agent the mean over 30 sampled rollouts, then the mean over agents",
            "best_of": BEST_OF,
            "best_of_samples": "the first 20 of the 30 sampled rollouts",
            "nll_nats": "teacher-forced negative log-likelihood of the true next displacement, mean per agent and predicted step",
            "seed": a.sample_seed,
        },
        "dataset": {"name": ds.card.name, "path": ds.root.display().to_string()},
        "preset": a.preset.name(),
        "train_configs": presets,
        "timing": timing,
        "jobs_side_by_side": workers,
        "wall_s": started.elapsed().as_secs_f64(),
        "rows": rows,
    });
    let jp = out.join("table.json");
    let mp = out.join("table.md");
    let text = serde_json::to_string_pretty(&doc)? + "\n";
    crate::fsutil::write_atomic(&jp, text.as_bytes())
        .with_context(|| format!("writing {}", jp.display()))?;
    crate::fsutil::write_atomic(&mp, md.as_bytes())
        .with_context(|| format!("writing {}", mp.display()))?;
    eprintln!("wrote {} and {}", mp.display(), jp.display());
    Ok(ExitCode::SUCCESS)
}
