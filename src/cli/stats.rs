//! `bench stats --dataset A [--scene S] [--part P] [--against B [--against-scene S2]
//! [--against-part P2]] [--json FILE]`: the crowd statistics of a dataset scene, or of two side by
//! side with the Wasserstein-1 distance and its ratio to the first one's spread.
//!
//! Which recordings are used is the rule of `data::stats::input` (synthetic: the whole run;
//! otherwise the scene's test part, which is the full recording of that camera); the first lines
//! of the output name them.

use super::outln;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use crate::data::Dataset;
use crate::data::stats::{
    CrowdStats, StatDistance, StatsInput, StatsPart, Summary, compare, crowd_stats,
    load_stats_input,
};

#[derive(Debug, Args)]
pub struct StatsArgs {
    /// Dataset name under datasets/ (eth_ucy) or a dataset directory.
    #[arg(long)]
    pub dataset: String,
    /// Scene of the dataset (default: its only scene).
    #[arg(long)]
    pub scene: Option<String>,
    /// Part of the split: auto = the whole run of a synthetic dataset, else the test part.
    #[arg(long, value_enum, default_value = "auto")]
    pub part: StatsPart,
    /// A second dataset to compare against; the first is the reference ("real") whose spread
    /// divides the distances.
    #[arg(long)]
    pub against: Option<String>,
    /// Scene of the second dataset (default: its only scene).
    #[arg(long)]
    pub against_scene: Option<String>,
    /// Part of the second dataset's split.
    #[arg(long, value_enum, default_value = "auto")]
    pub against_part: StatsPart,
    /// Write the statistics (and distances) as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

fn load(name: &str, scene: Option<&str>, part: StatsPart) -> anyhow::Result<StatsInput> {
    let ds = Dataset::open(name)?;
    Ok(load_stats_input(&ds, scene, part)?)
}

fn describe(tag: &str, input: &StatsInput) -> String {
    let recs: Vec<String> = input
        .recordings
        .iter()
        .map(|r| {
            format!(
                "{} ({} rows, {} pedestrians, dt {} s, frame step {})",
                r.name,
                r.rows.len(),
                r.num_peds(),
                r.dt_s,
                r.frame_step
            )
        })
        .collect();
    format!(
        "{tag}: {} scene {} part {}: {}",
        input.dataset,
        input.scene,
        input.part.name(),
        recs.join(", ")
    )
}

fn f(x: Option<f64>) -> String {
    match x {
        Some(v) if v.abs() >= 100.0 => format!("{v:.1}"),
        Some(v) => format!("{v:.3}"),
        None => "–".into(),
    }
}

fn one_table(st: &CrowdStats) -> String {
    let mut out = String::from(
        "| statistic | unit | n | mean | std | p5 | p25 | p50 | p75 | p95 |\n| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    for s in &st.stats {
        let m = &s.summary;
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            s.name,
            s.unit,
            m.n,
            f(m.mean),
            f(m.std),
            f(m.p5),
            f(m.p25),
            f(m.p50),
            f(m.p75),
            f(m.p95)
        ));
    }
    out
}

fn cell(m: &Summary) -> String {
    format!("{} / {} [{}, {}]", f(m.mean), f(m.p50), f(m.p5), f(m.p95))
}

fn pair_table(d: &[StatDistance]) -> String {
    let mut out = String::from(
        "| statistic | unit | A: mean / p50 [p5, p95] | B: mean / p50 [p5, p95] | n A | n B | W1 | W1/σ(A) |\n| --- | --- | --- | --- | ---: | ---: | ---: | ---: |\n",
    );
    for x in d {
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            x.name,
            x.unit,
            cell(&x.real),
            cell(&x.other),
            x.real.n,
            x.other.n,
            f(x.w1),
            f(x.w1_over_sigma)
        ));
    }
    out
}

fn side_json(input: &StatsInput, st: &CrowdStats) -> serde_json::Value {
    json!({
        "dataset": input.dataset,
        "scene": input.scene,
        "part": input.part,
        "recordings": st.recordings,
        "stats": st.stats,
    })
}

pub fn run(a: StatsArgs) -> anyhow::Result<ExitCode> {
    let ia = load(&a.dataset, a.scene.as_deref(), a.part)
        .with_context(|| format!("loading --dataset {}", a.dataset))?;
    let sa = crowd_stats(&ia.recordings);
    outln!("{}", describe("A", &ia));
    let doc = match &a.against {
        None => {
            outln!("\n{}", one_table(&sa));
            json!({"crowdbench_version": crate::VERSION, "a": side_json(&ia, &sa)})
        }
        Some(b) => {
            let ib = load(b, a.against_scene.as_deref(), a.against_part)
                .with_context(|| format!("loading --against {b}"))?;
            let sb = crowd_stats(&ib.recordings);
            outln!("{}", describe("B", &ib));
            let d = compare(&sa, &sb);
            outln!(
                "\nW1: exact Wasserstein-1 distance between the two sample distributions; W1/σ(A): divided by A's standard deviation.\n\n{}",
                pair_table(&d)
            );
            json!({
                "crowdbench_version": crate::VERSION,
                "a": side_json(&ia, &sa),
                "b": side_json(&ib, &sb),
                "distances": d,
                "distance_rule": "exact Wasserstein-1 between the empirical distributions (integral of |quantile difference|); w1_over_sigma divides by the standard deviation of a"
            })
        }
    };
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&doc)? + "\n";
        crate::fsutil::write_atomic(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
