//! `bench obstacles`: how well a dataset's obstacles fit its ground-truth tracks (the curation
//! check behind the figures in the dataset card), and a picture of every scene's tracks over its
//! obstacles to check the curation by eye.

use super::outln;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use crate::data::{Dataset, Part, obstacle_fit::obstacle_fit};
use crate::report::figures::render;
use crate::report::figures::scene::{SceneTracks, track_pieces};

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
    /// Directory of the pictures (`<scene>.png` and `.svg`: the test part's tracks over the
    /// obstacles) [default: reports/obstacles_<dataset>].
    #[arg(long)]
    pub figures: Option<PathBuf>,
}

pub fn run(a: ObstaclesArgs) -> anyhow::Result<ExitCode> {
    let ds = Dataset::open(&a.dataset)?;
    let scenes = match a.scene {
        Some(s) => {
            ds.scene(&s)?;
            vec![s]
        }
        None => ds.scenes(),
    };
    let fig_dir = a
        .figures
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports").join(format!("obstacles_{}", ds.card.name)));
    outln!(
        "{:<8} {:>9} {:>8} {:>9} {:>8} {:>10}  inside by obstacle",
        "scene",
        "positions",
        "inside",
        "inside %",
        "steps",
        "crossing %"
    );
    let card_path = ds.root.join("dataset.json");
    let mut card: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&card_path)
            .with_context(|| format!("reading {}", card_path.display()))?,
    )?;
    for scene in &scenes {
        let recs = ds.load(scene, Part::Test)?;
        let fit = obstacle_fit(&recs);
        card["scenes"][scene]["obstacle_fit"] = serde_json::json!({
            "rule": "share of the test recordings' ground-truth positions strictly inside a solid obstacle, and of their steps crossing a wall line (measured by `bench obstacles`)",
            "positions": fit.positions,
            "positions_inside": fit.positions_inside,
            "inside_pct": fit.inside_pct,
            "steps": fit.steps,
            "steps_crossing_walls": fit.steps_crossing_walls,
            "wall_crossing_pct": fit.wall_crossing_pct,
        });
        let by: Vec<String> = fit
            .inside_by_obstacle
            .iter()
            .map(|(label, n)| format!("{label} {n}"))
            .collect();
        outln!(
            "{:<8} {:>9} {:>8} {:>9.3} {:>8} {:>10.3}  {}",
            scene,
            fit.positions,
            fit.positions_inside,
            fit.inside_pct,
            fit.steps,
            fit.wall_crossing_pct,
            if by.is_empty() {
                "-".to_string()
            } else {
                by.join(", ")
            }
        );
        let plot = SceneTracks {
            title: format!(
                "{} / {}: test-part tracks over the curated obstacles",
                ds.card.name, scene
            ),
            obstacles: recs.first().map(|r| r.obstacles.as_slice()).unwrap_or(&[]),
            tracks: track_pieces(&recs),
        };
        render(&plot, &fig_dir, scene)?;
    }
    eprintln!(
        "wrote {} picture{} (PNG and SVG) to {}",
        scenes.len(),
        if scenes.len() == 1 { "" } else { "s" },
        fig_dir.display()
    );
    if a.update_card {
        let text = serde_json::to_string_pretty(&card)? + "\n";
        crate::fsutil::write_atomic(&card_path, text.as_bytes())
            .with_context(|| format!("writing {}", card_path.display()))?;
        eprintln!("wrote the figures into {}", card_path.display());
    }
    Ok(ExitCode::SUCCESS)
}
