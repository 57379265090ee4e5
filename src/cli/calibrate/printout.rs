//! What `bench calibrate` prints: the measured flows and visits, every choice tried (the
//! written ones marked) and the written scenario's fit rounds.

use crate::calibrate::Calibration;
use crate::calibrate::fit::SCORE_SEEDS;
use crate::calibrate::steering::Steering;
use crate::calibrate::waves;

/// What `bench calibrate` prints: what was read, the choices tried and the fit.
pub fn summary(c: &Calibration) -> String {
    let m = &c.measured;
    let mut s = format!(
        "read: {} tracks over {:.0} s ({} walkers, {} standers; {} walkers in no kept flow), annotation noise {:.4} m from {} walking samples\n\n| flow | origin | destination | tracks | rate /min | speed m/s | groups | dwell share | dwell s | pauses /min |\n| --- | --- | --- | ---: | ---: | --- | ---: | ---: | --- | ---: |\n",
        m.tracks,
        m.recorded_s,
        m.walkers,
        m.standers,
        m.walkers_left_out,
        m.noise_m,
        m.noise_samples
    );
    let r = |x: [f64; 4]| format!("[{:.1}, {:.1}, {:.1}, {:.1}]", x[0], x[1], x[2], x[3]);
    for (i, f) in m.flows.iter().enumerate() {
        s.push_str(&format!(
            "| flow_{i} | {} | {} | {} | {:.2} | {:.2} ± {:.2} | {:.2} | {:.2} | {:.1}–{:.1} | {:.2} |\n",
            r(f.origin),
            r(f.destination),
            f.tracks,
            f.rate_per_min,
            f.speed_mean_m_s,
            f.speed_std_m_s,
            f.group_fraction,
            f.dwell_fraction,
            f.dwell_s[0],
            f.dwell_s[1],
            f.pause_rate_per_min
        ));
    }
    if !m.visits.is_empty() {
        s.push_str("\n| visit | place | square | standers | rate /min | groups | stay s | standing on average |\n| --- | --- | --- | ---: | ---: | ---: | --- | ---: |\n");
    }
    for (i, v) in m.visits.iter().enumerate() {
        s.push_str(&format!(
            "| visit_{i} | [{:.2}, {:.2}] | {} | {} | {:.2} | {:.2} | {:.1}–{:.1} | {:.2} |\n",
            v.place[0],
            v.place[1],
            r(v.region),
            v.tracks,
            v.rate_per_min,
            v.group_fraction,
            v.stay_s[0],
            v.stay_s[1],
            v.mean_standing
        ));
    }
    s.push_str(&choices(c));
    s.push_str(&fit_rounds(c));
    s
}

/// The avoidances, drifts, arrival waves and noise spreads tried, the written ones marked.
fn choices(c: &Calibration) -> String {
    let mut s = String::new();
    s.push_str("\navoidance (each fitted; motion miss: sum of W1/σ over turning, acceleration, straightness and neighbour distance):\n");
    for a in &c.avoidance {
        s.push_str(&format!(
            "  {}: fit miss {:.3}, motion miss {:.3}{}\n",
            a.avoidance.name(),
            a.fit_miss,
            a.motion_miss,
            if a.chosen { "  (written)" } else { "" }
        ));
    }
    s.push_str("\nwandering at the written avoidance (one simulation each at its fitted factors; the closest refitted):\n");
    for w in &c.wander {
        s.push_str(&format!(
            "  {:.0}°{}: motion miss {:.3}, band medians {:.2}° past the 1° tolerance{}{}{}\n",
            w.wander_deg,
            if w.turns { " by turns" } else { " smooth" },
            w.motion_miss,
            w.band_p50_excess_deg,
            if w.eligible { "" } else { " (not eligible)" },
            w.refit_motion_miss
                .map(|m| format!(", refitted {m:.3}"))
                .unwrap_or_default(),
            if w.chosen { "  (written)" } else { "" }
        ));
    }
    if !c.wander.iter().any(|w| w.chosen) {
        s.push_str("  none written: no eligible drift came closer than walking straight (after its refit)\n");
    }
    s.push_str(&format!("\narrival waves ({} simulations each at the fitted factors, seeds from the scenario's; score: their mean motion miss + people per frame W1/σ; the closest refitted at the scenario's seed):\n", SCORE_SEEDS));
    if c.waves.is_empty() {
        s.push_str("  not tried: the fitted crowd's people per frame vary at least as much as the real ones\n");
    }
    if let Some(steady) = c.waves_steady_score {
        s.push_str(&format!("  steady rates: score {steady:.3}\n"));
    }
    for w in &c.waves {
        s.push_str(&format!(
            "  {}: score {:.3} ({:.3} at the scenario's seed), people per frame variance / mean {:.2}{}{}\n",
            waves::describe(w.shape),
            w.score,
            w.first_score,
            w.dispersion,
            w.refit_score
                .map(|m| format!(", refitted {m:.3}"))
                .unwrap_or_default(),
            match (w.chosen, w.refit_score) {
                (true, Some(r)) if r < w.first_score => "  (written, refitted)",
                (true, _) => "  (written at the factors fitted without waves)",
                _ => "",
            }
        ));
    }
    if !c.waves.is_empty() && !c.waves.iter().any(|w| w.chosen) {
        s.push_str("  none written: no waves came closer than steady rates\n");
    }
    s.push_str(&steerings(c));
    s.push_str(&noise_spreads(c));
    s
}

/// The relaxation times and repulsion strengths tried, the written one marked.
fn steerings(c: &Calibration) -> String {
    let mut s = format!(
        "\nsteering of the repulsion ({} simulations each at the fitted factors, seeds from the scenario's; their mean motion miss and band medians past the 1° tolerance; the closest eligible refitted at the scenario's seed):\n",
        SCORE_SEEDS
    );
    let Some(d) = c.steering_defaults_score else {
        s.push_str("  not tried (only with `--steering`, and only where the scene walks with the repulsion)\n");
        return s;
    };
    s.push_str(&format!(
        "  {} (defaults): motion miss {:.3}, band medians {:.2}° past\n",
        Steering::defaults().describe(),
        d.motion_miss,
        d.band_p50_excess_deg
    ));
    for t in &c.steering {
        s.push_str(&format!(
            "  {}: motion miss {:.3} ({:.3} at the scenario's seed), band medians {:.2}° past{}{}{}\n",
            t.steering.describe(),
            t.score.motion_miss,
            t.first_motion_miss,
            t.score.band_p50_excess_deg,
            if t.eligible { "" } else { " (not eligible)" },
            t.refit_motion_miss
                .map(|m| format!(", refitted {m:.3}"))
                .unwrap_or_default(),
            match (t.chosen, t.refitted) {
                (true, true) => "  (written, refitted)",
                (true, false) => "  (written at the factors fitted before)",
                _ => "",
            }
        ));
    }
    if !c.steering.iter().any(|t| t.chosen) {
        s.push_str("  none written: no eligible steering came closer than the defaults\n");
    }
    s
}

/// The annotation noise's spreads between walkers tried, the written one marked.
fn noise_spreads(c: &Calibration) -> String {
    let mut s = String::from(
        "\nannotation noise spread between walkers (one simulation each of the written scenario; score: motion miss + speed W1/σ):\n",
    );
    if c.noise.is_empty() {
        s.push_str("  not tried: no annotation noise is written\n");
    }
    for n in &c.noise {
        s.push_str(&format!(
            "  log-spread {}{}: score {:.3}{}\n",
            n.spread,
            if n.spread == 0.0 {
                " (one level for every walker)"
            } else {
                ""
            },
            n.score,
            if n.chosen { "  (written)" } else { "" }
        ));
    }
    s
}

/// The written scenario's fit rounds.
fn fit_rounds(c: &Calibration) -> String {
    let t = |x: &crate::calibrate::Targets| {
        format!(
            "walking {:.3} m/s, {:.2} people per frame (variance / mean {:.2}), standing {:.3}",
            x.walking_p50_m_s, x.people_per_frame, x.people_dispersion, x.standing_share
        )
    };
    let mut s = format!("\nfit of the written one (real: {}):\n", t(&c.real));
    for (k, f) in c.fit.iter().enumerate() {
        s.push_str(&format!(
            "  round {}: speed × {:.3}, rate × {:.3}, {} × {:.3}, bursts of {:.3} → {} (miss {:.3})\n",
            k + 1,
            f.speed_scale,
            f.rate_scale,
            c.dwell_by.factor_name(),
            f.dwell_scale,
            f.burst_size,
            t(&f.got),
            f.miss
        ));
    }
    s
}
