//! `bench obstacles`: how well a dataset's obstacles fit its ground truth (the curation check
//! behind the figures in the dataset card).

use std::process::ExitCode;

use anyhow::Context;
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
    /// Write the measured figures into each scene's `obstacle_fit` in the dataset card.
    #[arg(long)]
    pub update_card: bool,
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
    let card_path = ds.root.join("dataset.json");
    let mut card: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&card_path)
            .with_context(|| format!("reading {}", card_path.display()))?,
    )?;
    for scene in scenes {
        let recs = ds.load(&scene, Part::Test)?;
        let fit = obstacle_fit(&recs);
        card["scenes"][&scene]["obstacle_fit"] = serde_json::json!({
            "rule": "share of the test recordings' ground-truth positions strictly inside a solid obstacle, and of their steps crossing a wall line (measured by `bench obstacles`)",
            "positions": fit.positions,
            "positions_inside": fit.positions_inside,
            "inside_pct": fit.inside_pct,
            "steps": fit.steps,
            "steps_crossing_walls": fit.steps_crossing_walls,
            "wall_crossing_pct": fit.wall_crossing_pct,
        });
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
    if a.update_card {
        let text = serde_json::to_string_pretty(&card)? + "\n";
        crate::fsutil::write_atomic(&card_path, text.as_bytes())
            .with_context(|| format!("writing {}", card_path.display()))?;
        eprintln!("wrote the figures into {}", card_path.display());
    }
    Ok(ExitCode::SUCCESS)
}
