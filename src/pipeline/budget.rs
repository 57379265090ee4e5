//! `bench run`'s training budget for sparse crowds: the synthetic run's epoch holds at least as
//! many agents as the real run's, not only as many windows.
//!
//! Why. A preset caps an epoch at a number of windows (`default`: 1200), and the loss is summed
//! over a window's agents, so an epoch of sparse windows trains on fewer trajectories. The
//! synthetic hotel hour's training windows hold 2.6 agents on average, those of the real hotel
//! split (the other four scenes) 11.2: at 1200 windows the synthetic run saw a quarter of the
//! real run's trajectories per epoch, and on some crowds had not converged after its 4 epochs
//! (the steered hotel crowd: validation ADE 1.44, 0.96, 0.78, 0.61 m over the epochs; at the
//! same agents per epoch 0.42, 0.24, 0.22, 0.19 m; docs/calibration.md, "The repulsion's
//! steering"). A comparison of the two trainings should not depend on how crowded each side's
//! windows are.
//!
//! The rule: the synthetic run's windows per epoch are the preset's times the real training
//! windows' mean agent count over its own (rounded), and never fewer than the preset's. Why
//! not fewer: the presets' window counts were chosen on the real splits' validation parts as
//! a number of optimiser steps, and a dense crowd's epoch cut to a few hundred windows would
//! take a sixth of the steps (univ_like: about 30 agents a window against the univ split's
//! few); its synthetic run keeps the preset's windows and sees more agents than the real one,
//! as before. A preset that trains on every window each epoch (`paper`) is left as it is: it
//! has no budget to match.

use crate::data::{Protocol, Recording, windows_of};
use crate::train::TrainConfig;

/// The mean number of agents (pedestrians present in all 20 frames, the ones the loss scores)
/// per training window of `recs` under the standard protocol; `None` without a window.
pub fn agents_per_window(recs: &[Recording]) -> Option<f64> {
    let windows = windows_of(recs, &Protocol::default());
    if windows.is_empty() {
        return None;
    }
    let agents: usize = windows.iter().map(|w| w.agents.len()).sum();
    Some(agents as f64 / windows.len() as f64)
}

/// `cfg` with its windows per epoch raised from `own` agents per window to `target`'s (see the
/// module doc); unchanged when the preset trains on every window, either mean is missing, or
/// `own` windows hold at least `target`'s agents.
pub fn match_agents(mut cfg: TrainConfig, own: Option<f64>, target: Option<f64>) -> TrainConfig {
    if let (Some(w), Some(own), Some(target)) = (cfg.train_windows_per_epoch, own, target)
        && own > 0.0
        && target > own
    {
        let scaled = (w as f64 * target / own).round() as usize;
        cfg.train_windows_per_epoch = Some(scaled.max(w));
    }
    cfg
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelName;
    use crate::train::Preset;

    fn default_cfg() -> TrainConfig {
        TrainConfig::preset(Preset::Default, ModelName::Hh).unwrap()
    }

    #[test]
    fn sparse_windows_get_more_of_them() {
        let cfg = default_cfg();
        assert_eq!(cfg.train_windows_per_epoch, Some(1200));
        let sparse = match_agents(cfg.clone(), Some(2.5), Some(10.0));
        assert_eq!(sparse.train_windows_per_epoch, Some(4800));
        // The steered hotel crowd against the hotel split (2.72 and 11.24 agents a window).
        let hotel = match_agents(cfg, Some(2.72), Some(11.24));
        assert_eq!(hotel.train_windows_per_epoch, Some(4959));
    }

    #[test]
    fn dense_windows_every_window_presets_and_missing_means_are_left_alone() {
        let cfg = default_cfg();
        assert_eq!(match_agents(cfg.clone(), Some(12.0), Some(3.0)), cfg);
        assert_eq!(match_agents(cfg.clone(), Some(4.0), Some(4.0)), cfg);
        let mut all = default_cfg();
        all.train_windows_per_epoch = None;
        assert_eq!(match_agents(all.clone(), Some(2.0), Some(8.0)), all);
        assert_eq!(match_agents(cfg.clone(), None, Some(8.0)), cfg);
        assert_eq!(match_agents(cfg.clone(), Some(2.0), None), cfg);
        assert_eq!(match_agents(cfg.clone(), Some(0.0), Some(8.0)), cfg);
    }
}
