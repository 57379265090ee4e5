//! The report's runs section: every learned run with its directory, windows per epoch and best
//! epoch, and the preset's training settings under it. Split from `markdown.rs` when the
//! synthetic side's epoch budget was added.

use super::{RunReport, Side};
use crate::report::fmt_opt;

/// The terms the training loss adds to the NLL, as the config line says them ("" for the NLL
/// alone).
fn loss_terms(c: &crate::train::TrainConfig) -> String {
    let mut terms = Vec::new();
    if c.displacement_loss > 0.0 {
        terms.push(format!("{} × displacement error (m)", c.displacement_loss));
    }
    if c.obstacle_loss > 0.0 {
        terms.push(format!("{} × obstacle-margin depth (m)", c.obstacle_loss));
    }
    if terms.is_empty() {
        String::new()
    } else {
        format!(", loss NLL + {}", terms.join(" + "))
    }
}

/// The runs table and the preset's training settings under it.
pub(super) fn runs_table(r: &RunReport) -> String {
    if r.runs.is_empty() {
        return "No learned model was run.\n".into();
    }
    let mut s = String::from(
        "| model | trained on | dataset / split | run directory | windows per epoch | epochs | best epoch | best val ADE m | ended |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for e in &r.runs {
        s += &format!(
            "| {} | {} | {} / {} | `{}` | {} | {} | {} | {} | {} |\n",
            e.model,
            e.trained_on.name(),
            e.dataset,
            e.scene,
            e.dir,
            windows_text(e.config.train_windows_per_epoch),
            e.epochs_done,
            e.best_epoch
                .map(|b| b.to_string())
                .unwrap_or_else(|| "–".into()),
            fmt_opt(e.best_val_ade_m, 3),
            e.finished.as_deref().unwrap_or("not finished")
        );
    }
    let preset_run = r
        .runs
        .iter()
        .find(|e| e.trained_on == Side::Real)
        .or(r.runs.first());
    if let Some(e) = preset_run {
        let c = &e.config;
        s += &format!(
            "\nPreset `{}`: {} epochs at most (patience {}), batch {} windows, {} training windows per epoch{}, {} validation windows, Adam lr {}{}, clipping at global norm {}, rotation augmentation {}, scheduled sampling {}{}{}; seed {}. Every run's full config, data digest, weights digest and training revision are in `report.json` (`runs`).\n",
            c.preset.name(),
            c.epochs,
            c.patience,
            c.batch_size,
            windows_text(c.train_windows_per_epoch),
            synthetic_budget(r, c),
            c.val_windows
                .map(|w| w.to_string())
                .unwrap_or_else(|| "all".into()),
            c.lr,
            c.lr_decay_to
                .map(|f| format!(" decaying by a cosine to {f} × lr over the run"))
                .unwrap_or_default(),
            c.clip_global_norm,
            c.rotate,
            c.feed_predicted,
            loss_terms(c),
            c.weight_average
                .map(|d| format!(", weights averaged (decay {d} per step)"))
                .unwrap_or_default(),
            c.seed
        );
    }
    s
}

/// Training windows per epoch as the report writes them: the count, or "all" when the preset
/// trains on every window.
pub(super) fn windows_text(w: Option<usize>) -> String {
    w.map(|w| w.to_string()).unwrap_or_else(|| "all".into())
}

/// The clause saying that the synthetic runs' epochs were raised to the real runs' agents
/// ([`crate::pipeline::budget`]), when they were; "" otherwise.
fn synthetic_budget(r: &RunReport, preset: &crate::train::TrainConfig) -> String {
    let scaled = r.runs.iter().find(|e| {
        e.trained_on == Side::Synthetic
            && e.config.train_windows_per_epoch != preset.train_windows_per_epoch
    });
    match scaled {
        Some(e) => format!(
            " on the real split and {} on the synthetic one (its windows hold fewer agents, so its epoch is raised to as many agents as the real one's: the preset's windows times the real training windows' mean agent count over the synthetic ones')",
            windows_text(e.config.train_windows_per_epoch)
        ),
        None => String::new(),
    }
}
