//! The scalar sections of a scenario: social-force parameters, timing, split, protocol.

use super::ctx::Ctx;
use crate::data::Protocol;
use crate::error::num;
use crate::scenario::spec::ScenarioSpec;
use crate::scenario::{SocialForce, Split, Timing};

/// The validated social-force parameters (each within its physical range).
pub fn social_force(c: &mut Ctx, s: &ScenarioSpec) -> SocialForce {
    let f = &s.social_force;
    let d = SocialForce::default();
    SocialForce {
        tau_s: c.num(
            "social_force.tau_s",
            f.tau_s,
            d.tau_s,
            |x| (0.05..=10.0).contains(&x),
            "a relaxation time in seconds, 0.05 ≤ τ ≤ 10 (Helbing–Molnár: 0.5)",
        ),
        v_max_factor: c.num(
            "social_force.v_max_factor",
            f.v_max_factor,
            d.v_max_factor,
            |x| (1.0..=3.0).contains(&x),
            "a factor, 1 ≤ f ≤ 3",
        ),
        ped_v0_m2_s2: c.num(
            "social_force.ped_v0_m2_s2",
            f.ped_v0_m2_s2,
            d.ped_v0_m2_s2,
            |x| (0.0..=100.0).contains(&x),
            "a strength in m²/s², 0 ≤ V0 ≤ 100 (Helbing–Molnár: 2.1)",
        ),
        ped_sigma_m: c.num(
            "social_force.ped_sigma_m",
            f.ped_sigma_m,
            d.ped_sigma_m,
            |x| (0.01..=5.0).contains(&x),
            "a range in metres, 0.01 ≤ σ ≤ 5 (Helbing–Molnár: 0.3)",
        ),
        ped_step_s: c.num(
            "social_force.ped_step_s",
            f.ped_step_s,
            d.ped_step_s,
            |x| (0.0..=10.0).contains(&x),
            "a time in seconds, 0 ≤ t ≤ 10",
        ),
        obstacle_u0_m2_s2: c.num(
            "social_force.obstacle_u0_m2_s2",
            f.obstacle_u0_m2_s2,
            d.obstacle_u0_m2_s2,
            |x| (0.0..=1000.0).contains(&x),
            "a strength in m²/s², 0 ≤ U0 ≤ 1000 (Helbing–Molnár: 10)",
        ),
        obstacle_r_m: c.num(
            "social_force.obstacle_r_m",
            f.obstacle_r_m,
            d.obstacle_r_m,
            |x| (0.01..=5.0).contains(&x),
            "a range in metres, 0.01 ≤ R ≤ 5 (Helbing–Molnár: 0.2)",
        ),
        fov_deg: c.num(
            "social_force.fov_deg",
            f.fov_deg,
            d.fov_deg,
            |x| x > 0.0 && x <= 360.0,
            "an angle in degrees, 0 < fov ≤ 360",
        ),
        fov_outside_weight: c.num(
            "social_force.fov_outside_weight",
            f.fov_outside_weight,
            d.fov_outside_weight,
            |x| (0.0..=1.0).contains(&x),
            "a weight 0 ≤ w ≤ 1",
        ),
        group_cohesion_m_s2: c.num(
            "social_force.group_cohesion_m_s2",
            f.group_cohesion_m_s2,
            d.group_cohesion_m_s2,
            |x| (0.0..=10.0).contains(&x),
            "an acceleration in m/s², 0 ≤ a ≤ 10",
        ),
        hold_slack_m: c.num(
            "social_force.hold_slack_m",
            f.hold_slack_m,
            d.hold_slack_m,
            |x| (0.0..=2.0).contains(&x),
            "a distance in metres, 0 ≤ d ≤ 2",
        ),
        hold_push_m_s2: c.num(
            "social_force.hold_push_m_s2",
            f.hold_push_m_s2,
            d.hold_push_m_s2,
            |x| (0.0..=50.0).contains(&x),
            "an acceleration in m/s², 0 ≤ a ≤ 50",
        ),
        separate_bodies: f.separate_bodies.unwrap_or(d.separate_bodies),
        anticipation_k_m2_s2: c.num(
            "social_force.anticipation_k_m2_s2",
            f.anticipation_k_m2_s2,
            d.anticipation_k_m2_s2,
            |x| (0.0..=20.0).contains(&x),
            "an energy scale in m²/s², 0 ≤ k ≤ 20",
        ),
        anticipation_t0_s: c.num(
            "social_force.anticipation_t0_s",
            f.anticipation_t0_s,
            d.anticipation_t0_s,
            |x| x > 0.0 && x <= 30.0,
            "a time in seconds, 0 < τ0 ≤ 30",
        ),
        anticipation_horizon_s: c.num(
            "social_force.anticipation_horizon_s",
            f.anticipation_horizon_s,
            d.anticipation_horizon_s,
            |x| x > 0.0 && x <= 30.0,
            "a time in seconds, 0 < t ≤ 30",
        ),
        anticipation_range_m: c.num(
            "social_force.anticipation_range_m",
            f.anticipation_range_m,
            d.anticipation_range_m,
            |x| (crate::sim::steer::PED_CUTOFF_M..=20.0).contains(&x),
            "a distance in metres, 2.5 ≤ d ≤ 20",
        ),
        anticipation_max_m_s2: c.num(
            "social_force.anticipation_max_m_s2",
            f.anticipation_max_m_s2,
            d.anticipation_max_m_s2,
            |x| x > 0.0 && x <= 50.0,
            "an acceleration in m/s², 0 < a ≤ 50",
        ),
        wander_deg: c.num(
            "social_force.wander_deg",
            f.wander_deg,
            d.wander_deg,
            |x| (0.0..=45.0).contains(&x),
            "an angle in degrees, 0 ≤ θ ≤ 45",
        ),
        wander_tau_s: c.num(
            "social_force.wander_tau_s",
            f.wander_tau_s,
            d.wander_tau_s,
            |x| (0.5..=60.0).contains(&x),
            "a time in seconds, 0.5 ≤ τ ≤ 60",
        ),
        wander_turns: {
            let turns = f.wander_turns.unwrap_or(d.wander_turns);
            if turns && f.wander_deg.unwrap_or(d.wander_deg) == 0.0 {
                c.push(
                    "social_force.wander_turns",
                    turns,
                    "false unless social_force.wander_deg > 0 (the turns' spread)",
                );
            }
            turns
        },
    }
}

/// The validated timing.
pub fn timing(c: &mut Ctx, s: &ScenarioSpec) -> Timing {
    let pos = |x: f64| x > 0.0;
    let t = &s.simulation;
    let dt = c.num(
        "simulation.dt_s",
        t.dt_s,
        0.04,
        |x| x > 0.0 && x <= 0.1,
        "a step in seconds, 0 < dt ≤ 0.1",
    );
    let warmup = c.num(
        "simulation.warmup_s",
        t.warmup_s,
        0.0,
        |x| (0.0..=3600.0).contains(&x),
        "a time in seconds, 0 ≤ t ≤ 3600",
    );
    let duration = c.num(
        "simulation.duration_s",
        t.duration_s,
        300.0,
        |x| x > 0.0 && x <= 36000.0,
        "a time in seconds, 0 < t ≤ 36000",
    );
    let record = c.num(
        "simulation.record_step_s",
        t.record_step_s,
        0.4,
        pos,
        "a sampling step in seconds > 0",
    );
    let stuck = c.num(
        "simulation.stuck_after_s",
        t.stuck_after_s,
        20.0,
        pos,
        "a time in seconds > 0",
    );
    let noise = c.num(
        "simulation.position_noise_m",
        t.position_noise_m,
        0.0,
        |x| (0.0..=0.5).contains(&x),
        "a standard deviation in metres, 0 ≤ σ ≤ 0.5",
    );
    let noise_spread = c.num(
        "simulation.position_noise_spread",
        t.position_noise_spread,
        0.0,
        |x| (0.0..=2.0).contains(&x),
        "a log-spread, 0 ≤ s ≤ 2",
    );
    if noise_spread > 0.0 && noise == 0.0 {
        c.push(
            "simulation.position_noise_spread",
            num(noise_spread),
            "0 unless simulation.position_noise_m > 0 (the noise it spreads)",
        );
    }
    let ratio = record / dt;
    let steps_per_record = ratio.round();
    if dt > 0.0
        && record > 0.0
        && ((ratio - steps_per_record).abs() > 1e-6 || steps_per_record < 1.0)
    {
        c.push(
            "simulation.record_step_s",
            num(record),
            &format!("a whole multiple of simulation.dt_s ({} s)", num(dt)),
        );
    }
    if duration.is_finite() && record > 0.0 && duration < record {
        c.push(
            "simulation.duration_s",
            num(duration),
            &format!("at least one recording step ({} s)", num(record)),
        );
    }
    Timing {
        dt_s: dt,
        warmup_s: warmup,
        duration_s: duration,
        record_step_s: record,
        steps_per_record: steps_per_record as u32,
        stuck_after_s: stuck,
        position_noise_m: noise,
        position_noise_spread: noise_spread,
    }
}

/// The validated split fractions.
pub fn split(c: &mut Ctx, s: &ScenarioSpec) -> Split {
    let sp = &s.split;
    let frac = |x: f64| (0.0..=1.0).contains(&x);
    let split = Split {
        train: c.num("split.train", sp.train, 0.7, frac, "a fraction 0 ≤ f ≤ 1"),
        val: c.num("split.val", sp.val, 0.1, frac, "a fraction 0 ≤ f ≤ 1"),
        test: c.num("split.test", sp.test, 0.2, frac, "a fraction 0 ≤ f ≤ 1"),
    };
    let sum = split.train + split.val + split.test;
    if (sum - 1.0).abs() > 1e-9 {
        c.push(
            "split",
            format!(
                "train {} + val {} + test {} = {}",
                num(split.train),
                num(split.val),
                num(split.test),
                num(sum)
            ),
            "fractions that sum to 1",
        );
    }
    if split.train <= 0.0 || split.test <= 0.0 {
        c.push(
            "split",
            format!("train {}, test {}", num(split.train), num(split.test)),
            "train > 0 and test > 0",
        );
    }
    split
}

/// The protocol: only the one train and eval use.
pub fn protocol(c: &mut Ctx, s: &ScenarioSpec) -> Protocol {
    let obs = s.protocol.obs.unwrap_or(8);
    let pred = s.protocol.pred.unwrap_or(12);
    // `bench train` and `bench eval` use the ETH/UCY protocol, obs 8 / pred 12, on every
    // dataset; a scenario asking for another would be written to the card and then ignored, so
    // it is refused (the field stays so that older files which spell out 8 / 12 still read).
    if obs != 8 {
        c.push(
            "protocol.obs",
            obs,
            "8 (train and eval use the ETH/UCY protocol, 8 observed steps)",
        );
    }
    if pred != 12 {
        c.push(
            "protocol.pred",
            pred,
            "12 (train and eval use the ETH/UCY protocol, 12 predicted steps)",
        );
    }
    Protocol { obs, pred }
}
