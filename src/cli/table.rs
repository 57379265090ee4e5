//! `bench table`: the paper's Table 1 for our runs. Trains what is missing (leave-one-scene-out,
//! one run per model and scene), evaluates every model on every scene's test part under the
//! three protocols, and writes Markdown and JSON.

use super::{out, outln};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::data::Dataset;
use crate::model::ModelName;
use crate::model::predict::Sampling;
use crate::pipeline::augment::table_sources;
use crate::pipeline::job::AugmentSource;
use crate::pipeline::progress::Progress;
use crate::pipeline::table::{TableRequest, ordered, table};
use crate::pipeline::{EvalSettings, estimate};
use crate::report::output::{check_output, json_text, write_dir_atomic, write_file};
use crate::train::Preset;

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
    /// Training preset of the learned models (and the evaluation settings that go with it).
    #[arg(long, value_enum, default_value = "default")]
    pub preset: Preset,
    /// Where the runs live (`<runs>/<dataset>/<scene>/<model>_<preset>`); finished runs are
    /// reused, unfinished ones resumed.
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    /// Output directory [default: reports/table_<dataset>_<preset>, with the scenes and models
    /// appended when they are not all of them].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seed of the sampled rollouts.
    #[arg(long, default_value_t = 0)]
    pub sample_seed: u64,
    /// How the sampled rollouts are drawn [default: the preset's; see the README, "Sampled
    /// rollouts"].
    #[arg(long, value_enum)]
    pub sampling: Option<Sampling>,
    /// (model, scene) jobs run side by side (0: the machine's available parallelism). burn's CPU
    /// backend computes on one thread, so on 2 cores two jobs at once halve the time; the
    /// numbers do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Runs per learned model and scene: K ≥ 2 trains a seed ensemble (the preset's seed 42 in
    /// the canonical run directory, seeds 43 … 41 + K in `<model>_<preset>_seed<S>` beside it)
    /// and scores it as one row `<model>_xK`: the mean of the members' mean rollouts, their
    /// samples mixed (README, "Seed ensembles"). 1: one run each.
    #[arg(long, default_value_t = 1)]
    pub members: usize,
    /// Add this dataset's train part to every learned run's training data (repeatable; a
    /// synthetic crowd `bench simulate` wrote), checked as `bench train --augment` checks it; a
    /// crowd fitted to a scene (its card's `real`) is left out of the runs held out for that
    /// scene. The runs go to `<model>_<preset>_with_<names>`.
    #[arg(long, value_name = "DATASET")]
    pub augment: Vec<String>,
}

/// `reports/table_<dataset>_<preset>[_scenes-…][_models-…]`: named after what it holds.
fn default_out(
    ds: &Dataset,
    a: &TableArgs,
    scenes: &[String],
    augment: &[(AugmentSource, Option<String>)],
) -> PathBuf {
    let mut name = format!("table_{}_{}", ds.card.name, a.preset.name());
    if scenes.len() < ds.scenes().len() {
        name += &format!("_scenes-{}", scenes.join("-"));
    }
    let all: Vec<ModelName> = ModelName::ALL.to_vec();
    if a.models != all {
        let m: Vec<&str> = a.models.iter().map(|m| m.name()).collect();
        name += &format!("_models-{}", m.join("-"));
    }
    if a.members > 1 {
        name += &format!("_x{}", a.members);
    }
    if !augment.is_empty() {
        let names: Vec<&str> = augment.iter().map(|(s, _)| s.name.as_str()).collect();
        name += &format!("_with_{}", names.join("+"));
    }
    PathBuf::from("reports").join(name)
}

pub fn run(a: TableArgs) -> anyhow::Result<ExitCode> {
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
    let augment = table_sources(&a.augment)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| default_out(&ds, &a, &scenes, &augment));
    if !(1..=20).contains(&a.members) {
        return Err(super::UsageError(format!(
            "--members: found {}, expected 1 to 20 runs per learned model and scene",
            a.members
        ))
        .into());
    }
    let settings = EvalSettings::for_preset(a.preset, a.sample_seed).with_sampling(a.sampling);
    let most = crate::pipeline::predictor::max_members(&settings);
    if a.members > most {
        return Err(super::UsageError(format!(
            "--members: found {}, but preset {} scores best-of-{} of {} samples per agent; expected at most {most} members, so that each gives one of them",
            a.members,
            a.preset.name(),
            settings.best_of,
            settings.samples
        ))
        .into());
    }
    // Before hours of work: the output must be writable and not somebody else's directory.
    check_output(&out, "table.json")?;
    let req = TableRequest {
        dataset: ds.clone(),
        scenes: scenes.clone(),
        models: a.models.clone(),
        preset: a.preset,
        runs: a.runs.clone(),
        settings,
        workers: a.jobs,
        members: a.members,
        augment,
    };
    let progress = Progress::new(true);
    progress.line(estimate::table_line(&req)?);
    let report = table(&req, &progress)?;
    if a.preset == Preset::Quick {
        outln!(
            "preset quick: a smoke test (tiny models, {}), not a result",
            settings.describe()
        );
    }
    out!("{}", crate::report::text::format_rows(&report.rows));
    let md = report.markdown();
    write_dir_atomic(&out, |dir| {
        let jp = dir.join("table.json");
        write_file(dir, "table.json", json_text(&jp, &report)?.as_bytes())?;
        write_file(dir, "table.md", md.as_bytes())
    })?;
    eprintln!(
        "wrote {} and {}",
        out.join("table.md").display(),
        out.join("table.json").display()
    );
    Ok(ExitCode::SUCCESS)
}
