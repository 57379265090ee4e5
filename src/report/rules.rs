//! The rules behind every number, written beside every table (JSON and text).

use serde_json::json;

use crate::eval::{CRITICAL_RULE, MetricConfig};
use crate::pipeline::EvalSettings;

/// The protocol and every metric's rule and parameters.
pub fn metric_rules(cfg: &MetricConfig, dt_s: f64) -> serde_json::Value {
    json!({
        "obs": cfg.protocol.obs,
        "pred": cfg.protocol.pred,
        "dt_s": dt_s,
        "window_rule": "sgan",
        "window_rule_text": "20 consecutive present frames, stride 1; a pedestrian counts if present in all 20; a window is kept if at least 2 count",
        "best_of_rule": "per_agent",
        "best_of_rule_text": "minADE_K and minFDE_K: the minimum over the K samples per agent, each chosen independently (Social-STGCNN / Trajectron++)",
        "ade_fde": "mean over evaluated agents (all counted pedestrians of all windows) of the mean / final Euclidean error in metres",
        "ped_collision": {
            "rule": "trajnetplusplus",
            "person_radius_m": cfg.ped_collision.person_radius_m,
            "threshold_m": 2.0 * cfg.ped_collision.person_radius_m,
            "inter_parts": cfg.ped_collision.inter_parts,
            "frames": "prediction frames both tracks have",
            "col_pred": "Col-I: vs the other agents' predictions in the window",
            "col_gt": "Col-II: vs ground-truth neighbours (everyone in the window except those first seen after the observed part)",
            "unit": "% of evaluated agents"
        },
        "obstacle_collision": {
            "rule": "swept_disc_parry2d",
            "body_radius_m": cfg.body_radius_m,
            "path": "the last observed position followed by the predicted positions, joined by straight steps",
            "unit": "% of predicted trajectories; gt_obstacle_col_pct is the ground truth's own rate"
        },
        "obstacle_critical": {
            "rule": CRITICAL_RULE,
            "body_radius_m": cfg.body_radius_m,
            "fields": "critical_agents, critical_windows (windows with at least one such agent), critical_ade_m / critical_fde_m / critical_obstacle_col_pct of the model on those agents"
        }
    })
}

/// How the sampled figures of the learned models were computed.
pub fn sampling_rules(s: &EvalSettings) -> serde_json::Value {
    json!({
        "settings": s,
        "text": s.describe(),
        "paper_rule": format!("paper_ade_m / paper_fde_m: per agent the mean over {} sampled rollouts, then the mean over agents", s.samples),
        "best_of_samples": format!("the first {} of the {} sampled rollouts", s.best_of, s.samples),
        "nll_nats": "teacher-forced negative log-likelihood of the true next displacement, mean per agent and predicted step",
    })
}

/// The rules in one paragraph, printed under terminal tables.
pub fn rules_text(cfg: &MetricConfig, dt_s: f64) -> String {
    format!(
        "rules: SGAN windows (obs {}, pred {}, dt {} s); ADE/FDE in m, mean over agents; minADE/minFDE best-of-K per agent; \
         paper = mean over the sampled rollouts (learned models); NLL nats per agent and step, teacher-forced; \
         Col-I/Col-II as Trajnet++ (person radius {} m, inter_parts {}), % of agents; \
         Obst: swept disc r {} m vs obstacles (parry2d), % of trajectories; GT = ground truth's own rate; \
         crit = {CRITICAL_RULE}; average = unweighted mean of scenes",
        cfg.protocol.obs,
        cfg.protocol.pred,
        dt_s,
        cfg.ped_collision.person_radius_m,
        cfg.ped_collision.inter_parts,
        cfg.body_radius_m
    )
}
