//! `bench obstacles`: how well a dataset's obstacles fit its ground truth (the curation check
//! behind the figures in the dataset card).

use std::process::ExitCode;

use clap::Args;

use crate::data::{Dataset, Part, obstacle_fit::obstacle_fit};

#[derive(Debug, Args)]
pub struct ObstaclesArgs {
    /// Dataset name under datasets/ or a dataset directory.
    #[arg(long, default_value = "eth_ucy")]
    pub dataset: String,
    /// Only this scene.
    #[arg(long)]
    pub scene: Option<String>,
}

pub fn run(a: ObstaclesArgs) -> anyhow::Result<ExitCode> {
    let ds = Dataset::open(&a.dataset)?;
    let scenes = match a.scene {
        Some(s) => vec![s],
        None => ds.scenes(),
    };
    println!(
        "{:<8} {:>9} {:>8} {:>9} {:>8} {:>9}  inside by obstacle",
        "scene", "positions", "inside", "inside %", "steps", "crossing %"
    );
    for scene in scenes {
        let recs = ds.load(&scene, Part::Test)?;
        let fit = obstacle_fit(&recs);
        println!(
            "{:<8} {:>9} {:>8} {:>9.3} {:>8} {:>9.3}  {:?}",
            scene,
            fit.positions,
            fit.positions_inside,
            fit.inside_pct,
            fit.steps,
            fit.wall_crossing_pct,
            fit.inside_by_obstacle
        );
    }
    Ok(ExitCode::SUCCESS)
}
