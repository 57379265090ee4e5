//! The search a calibration runs over a measured scene (see the module doc of [`super`]):
//! the fit with each avoidance, then a drift of the walking direction, then arrival waves, then
//! (with `--steering`) the repulsion's steering, then the annotation noise's spread between walkers, each step starting from the scenario the one
//! before kept.

use super::avoidance::{self, Avoidance, AvoidanceTrial};
use super::fit::{self, CalibrateError, Fitted};
use super::steering::{self, Steering, SteeringTrial};
use super::{
    Calibration, FitRound, Measured, Targets, measure, noise, spec, targets_of, wander, waves,
};
use crate::data::Recording;
use crate::data::stats::{CrowdStats, crowd_stats};
use crate::geometry::ObstacleSpec;
use crate::scenario::WaveShape;
use crate::scenario::spec::ScenarioSpec;

/// What to calibrate and how.
#[derive(Debug, Clone)]
pub struct CalibrateRequest<'a> {
    /// The command line that writes the scenario (quoted in its description).
    pub command: &'a str,
    /// The real scene's name (`real` of the scenario).
    pub scene: &'a str,
    /// Name of the scenario written.
    pub name: &'a str,
    /// Where the recordings came from, for the description.
    pub source: String,
    pub seed: u64,
    /// Fit rounds (0: the raw measurements).
    pub rounds: usize,
    /// Simulated duration, s (`None`: the real recording's length): a longer run gives the
    /// same crowd more windows to train and test on.
    pub duration_s: Option<f64>,
    /// Fit bursty arrivals too (the fourth factor; without it every flow arrives one at a time
    /// and the dispersion does not count in the fit's miss).
    pub bursts: bool,
    /// Search the repulsion's steering ([`steering`]; without it the stage is skipped).
    pub steering: bool,
    /// The scenario file's path (named in messages; nothing is written there by this).
    pub path: &'a std::path::Path,
    /// Tracks an (entry, exit) pair needs to be a flow ([`super::MIN_FLOW_TRACKS`] by default;
    /// 0 keeps every route, as 1 does; `bench calibrate` refuses it).
    pub min_flow_tracks: usize,
    /// What the dwelling factor scales: the share of stoppers or their stays.
    pub dwell_by: spec::DwellFit,
}

/// The measured scene a calibration builds its scenarios from.
struct Scene<'a> {
    req: &'a CalibrateRequest<'a>,
    measured: &'a Measured,
    obstacles: &'a [ObstacleSpec],
    real: Targets,
    real_stats: &'a CrowdStats,
    /// People standing on average in the visits (they do not depend on the rate factor).
    standing: f64,
}

/// The behaviours a scenario is built with besides the fit's factors.
#[derive(Debug, Clone, Copy)]
struct Behaviours {
    avoidance: Avoidance,
    drift: wander::Drift,
    /// Arrival waves (`None`: steady rates).
    waves: Option<WaveShape>,
    /// Relaxation time and repulsion strength (`None`: the avoidance's own).
    steering: Option<Steering>,
    /// Log-spread of the walkers' annotation noise scales (0: one level).
    noise_spread: f64,
}

/// The scenario a step keeps, and what the next one starts from.
struct Kept {
    spec: ScenarioSpec,
    stats: CrowdStats,
    rounds: Vec<FitRound>,
    factors: [f64; 4],
    behaviours: Behaviours,
}

impl Scene<'_> {
    fn build(&self, b: Behaviours, factors: [f64; 4]) -> ScenarioSpec {
        let description = spec::description(
            self.req,
            self.measured,
            &self.real,
            factors,
            b.avoidance,
            (b.drift, b.waves, b.steering, b.noise_spread),
        );
        let mut s = spec::scenario_spec(
            self.req.name,
            description,
            self.req.scene,
            self.req.seed,
            self.measured,
            self.obstacles.to_vec(),
            (factors, b.avoidance, self.req.dwell_by),
        );
        if let Some(d) = self.req.duration_s {
            s.simulation.duration_s = Some(d);
        }
        let s = waves::with_waves(wander::with_wander(s, b.drift), b.waves);
        let s = match b.steering {
            Some(st) => steering::with_steering(s, st),
            None => s,
        };
        noise::with_noise_spread(s, b.noise_spread)
    }

    /// The fit ([`fit::fit`]) of the scenario with behaviours `b`, from the factors `start`.
    fn fit(&self, b: Behaviours, start: [f64; 4]) -> Result<Fitted, CalibrateError> {
        let build = |factors: [f64; 4]| self.build(b, factors);
        let r = self.req;
        fit::fit(
            &build,
            self.real,
            self.standing,
            r.rounds,
            r.bursts,
            r.path,
            start,
        )
    }
}

fn kept(f: Fitted, behaviours: Behaviours) -> Kept {
    Kept {
        spec: f.spec,
        stats: f.stats,
        rounds: f.rounds,
        factors: f.factors,
        behaviours,
    }
}

/// Fits the scene with each avoidance; keeps the one whose walking motion is closer to the real
/// recording (a tie keeps the first, the repulsion). Returns it with its motion miss.
fn fit_avoidances(scene: &Scene) -> Result<(Kept, f64, Vec<AvoidanceTrial>), CalibrateError> {
    let mut trials = Vec::new();
    let mut best: Option<(usize, f64, Kept)> = None;
    for (k, avoidance) in Avoidance::ALL.into_iter().enumerate() {
        let b = Behaviours {
            avoidance,
            drift: wander::Drift::NONE,
            waves: None,
            steering: None,
            noise_spread: 0.0,
        };
        let fitted = scene.fit(b, [1.0; 4])?;
        let motion = avoidance::motion_miss(scene.real_stats, &fitted.stats);
        trials.push(AvoidanceTrial {
            avoidance,
            fit_miss: fitted
                .rounds
                .iter()
                .map(|r| r.miss)
                .fold(f64::INFINITY, f64::min),
            motion_miss: motion,
            chosen: false,
        });
        if best.as_ref().is_none_or(|b| motion < b.1) {
            best = Some((k, motion, kept(fitted, b)));
        }
    }
    let (chosen, motion, straight) = best.expect("two avoidances tried");
    trials[chosen].chosen = true;
    Ok((straight, motion, trials))
}

/// The drift ([`wander`]), tried at the straight walkers' fitted factors; the closest eligible
/// spread is refitted and kept if its motion is still closer and still eligible.
fn add_drift(
    scene: &Scene,
    straight: Kept,
    motion: f64,
) -> Result<(Kept, Vec<wander::WanderTrial>), CalibrateError> {
    let real = scene.real_stats;
    let base = wander::band_p50_excess(real, &straight.stats);
    let mut spreads = wander::try_spreads(&straight.spec, real, base, scene.req.path)?;
    let Some(k) = wander::best_spread(&spreads, motion) else {
        return Ok((straight, spreads));
    };
    let b = Behaviours {
        drift: spreads[k].drift(),
        ..straight.behaviours
    };
    let refit = scene.fit(b, straight.factors)?;
    let refit_motion = avoidance::motion_miss(real, &refit.stats);
    spreads[k].refit_motion_miss = Some(refit_motion);
    let still = wander::eligible(wander::band_p50_excess(real, &refit.stats), base);
    if refit_motion < motion && still {
        spreads[k].chosen = true;
        return Ok((kept(refit, b), spreads));
    }
    Ok((straight, spreads))
}

/// Arrival waves ([`waves`]), tried if the kept crowd's count of people varies less than the
/// real one; the closest spread, if closer than steady rates, is written refitted or at the
/// kept factors, whichever scores lower. The drift's band rule is not checked again: the
/// waves' score holds the band medians' W1 (the motion miss), and the drift stays as chosen.
fn add_waves(scene: &Scene, steady: Kept) -> Result<(Kept, WavesTried), CalibrateError> {
    let real = scene.real_stats;
    if targets_of(&steady.stats).people_dispersion >= scene.real.people_dispersion {
        return Ok((steady, (Vec::new(), None)));
    }
    let first = waves::score(real, &steady.stats);
    let without = waves::mean_score(&steady.spec, first, real, scene.req.path)?;
    let (mut trials, mut stats) = waves::try_waves(&steady.spec, real, scene.req.path)?;
    let Some(k) = waves::best_waves(&trials, without) else {
        return Ok((steady, (trials, Some(without))));
    };
    let b = Behaviours {
        waves: Some(trials[k].shape),
        ..steady.behaviours
    };
    let refit = scene.fit(b, steady.factors)?;
    let refit_score = waves::score(real, &refit.stats);
    trials[k].refit_score = Some(refit_score);
    trials[k].chosen = true;
    // The refit's first round simulates the trial's scenario itself (the same factors), so the
    // trial is written when its refit does not come closer: a single run's count varies by
    // chance, and the fit picks its round by the mean figures only. Both are one run at the
    // scenario's seed, so the refit is compared with the trial's run at that seed.
    if refit_score < trials[k].first_score {
        return Ok((kept(refit, b), (trials, Some(without))));
    }
    let trial = unrefitted(scene, b, steady.factors, stats.swap_remove(k), &refit);
    Ok((trial, (trials, Some(without))))
}

/// A trial written at the factors fitted before it, with behaviours `b`: its scenario, its
/// run at the scenario's seed (`stats`), and as its fit the refit's first round, which
/// simulated that very scenario.
fn unrefitted(
    scene: &Scene,
    b: Behaviours,
    factors: [f64; 4],
    stats: CrowdStats,
    refit: &Fitted,
) -> Kept {
    Kept {
        spec: scene.build(b, factors),
        stats,
        rounds: refit.rounds[..1].to_vec(),
        factors,
        behaviours: b,
    }
}

/// The waves tried and the mean score of steady rates they were compared with.
type WavesTried = (Vec<waves::WaveTrial>, Option<f64>);

/// The repulsion's relaxation time and strength ([`steering`]), tried if the request asks
/// for it and the kept scene walks with the elliptical repulsion; the closest eligible pair,
/// if closer than the defaults over the scoring seeds, is written refitted if the refit comes
/// closer at the scenario's seed and its band medians stay eligible there, else at the kept
/// factors.
fn add_steering(scene: &Scene, waved: Kept) -> Result<(Kept, SteeringTried), CalibrateError> {
    if !scene.req.steering || waved.behaviours.avoidance != Avoidance::Repulsion {
        return Ok((waved, (Vec::new(), None)));
    }
    let (real, path) = (scene.real_stats, scene.req.path);
    let first = steering::motion_and_band(real, &waved.stats);
    let base = steering::seeds_score(&waved.spec, first, real, path)?;
    let (mut trials, mut stats) = steering::try_steering(&waved.spec, real, base, path)?;
    let Some(k) = steering::best_steering(&trials, base.motion_miss) else {
        return Ok((waved, (trials, Some(base))));
    };
    trials[k].chosen = true;
    let b = Behaviours {
        steering: Some(trials[k].steering),
        ..waved.behaviours
    };
    let refit = scene.fit(b, waved.factors)?;
    let (refit_motion, refit_band) = steering::motion_and_band(real, &refit.stats);
    trials[k].refit_motion_miss = Some(refit_motion);
    let still = wander::eligible(refit_band, base.band_p50_excess_deg);
    if refit_motion < trials[k].first_motion_miss && still {
        trials[k].refitted = true;
        return Ok((kept(refit, b), (trials, Some(base))));
    }
    let trial = unrefitted(scene, b, waved.factors, stats.swap_remove(k), &refit);
    Ok((trial, (trials, Some(base))))
}

/// The steerings tried and the defaults' score they were compared with.
type SteeringTried = (Vec<SteeringTrial>, Option<steering::SeedsScore>);

/// The annotation noise's spread between walkers ([`noise`]), tried if the scene has noise;
/// the closest spread, if closer than one level for all, is written. The motion does not
/// change with it, so nothing is refitted and the fit's rounds stay.
fn add_noise_spread(
    scene: &Scene,
    kept: Kept,
) -> Result<(Kept, Vec<noise::NoiseTrial>), CalibrateError> {
    if kept.spec.simulation.position_noise_m.unwrap_or(0.0) <= 0.0 {
        return Ok((kept, Vec::new()));
    }
    let real = scene.real_stats;
    let mut trials = vec![noise::NoiseTrial {
        spread: 0.0,
        score: noise::score(real, &kept.stats),
        chosen: false,
    }];
    let (tried, mut stats) = noise::try_spreads(&kept.spec, real, scene.req.path)?;
    trials.extend(tried);
    let Some(k) = noise::best_spread(&trials[1..], trials[0].score) else {
        trials[0].chosen = true;
        return Ok((kept, trials));
    };
    trials[k + 1].chosen = true;
    let b = Behaviours {
        noise_spread: trials[k + 1].spread,
        ..kept.behaviours
    };
    // The trial simulated this scenario (the description aside, which the simulation does not
    // read), so its statistics are the written file's.
    let spec = scene.build(b, kept.factors);
    let stats = stats.swap_remove(k);
    Ok((
        Kept {
            spec,
            stats,
            behaviours: b,
            ..kept
        },
        trials,
    ))
}

/// Calibrates a scenario to `recordings` with the scene's `obstacles` (module doc).
pub fn calibrate(
    recordings: &[Recording],
    obstacles: Vec<ObstacleSpec>,
    req: &CalibrateRequest<'_>,
) -> Result<Calibration, CalibrateError> {
    let measured = measure(recordings, req.min_flow_tracks);
    if measured.flows.is_empty() {
        return Err(CalibrateError::NoWalkers(req.source.clone()));
    }
    let real_stats = crowd_stats(recordings);
    let scene = Scene {
        req,
        measured: &measured,
        obstacles: &obstacles,
        real: targets_of(&real_stats),
        real_stats: &real_stats,
        standing: measured.visits.iter().map(|v| v.mean_standing).sum(),
    };
    let (straight, motion, avoidance) = fit_avoidances(&scene)?;
    let (drifted, wander) = add_drift(&scene, straight, motion)?;
    let (waved, (waves, waves_steady_score)) = add_waves(&scene, drifted)?;
    let (steered, (steering, steering_defaults_score)) = add_steering(&scene, waved)?;
    let (written, noise) = add_noise_spread(&scene, steered)?;
    let real = scene.real;
    Ok(Calibration {
        spec: written.spec,
        measured,
        real,
        real_stats,
        fit: written.rounds,
        dwell_by: req.dwell_by,
        avoidance,
        wander,
        waves,
        waves_steady_score,
        steering,
        steering_defaults_score,
        noise,
    })
}
