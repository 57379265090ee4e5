//! A scenario's synthetic dataset, as a cache entry: `datasets/synthetic/<name>/` is reused when
//! its card says it was simulated from the same scenario bytes (SHA-256, which covers the seed
//! and every parameter) by the same crate version; otherwise the scenario is simulated and the
//! dataset replaced (only a dataset `bench simulate` wrote is ever replaced).

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::PipelineError;
use super::progress::Progress;
use crate::data::Dataset;
use crate::scenario::Scenario;
use crate::sim::dataset::{replaceable, write_dataset};
use crate::sim::{RunStats, SimOutput, Simulation, finish};

/// The default dataset directory of a scenario.
pub fn default_dir(sc: &Scenario) -> PathBuf {
    PathBuf::from("datasets/synthetic").join(&sc.name)
}

/// How the dataset came to be.
#[derive(Debug, Clone)]
pub enum SimStatus {
    /// The dataset on disk matches the scenario and crate version.
    Cached,
    /// Simulated now: loop seconds and the run's statistics.
    Simulated {
        setup_s: f64,
        loop_s: f64,
        output: Box<SimOutput>,
    },
}

/// Whether the dataset at `dir` was simulated from exactly this scenario (its file's SHA-256
/// and its seed, which [`Scenario::with_seed`] can change) by this version and revision of the
/// simulator ([`crate::sim::REVISION`]).
pub fn is_current(dir: &Path, sc: &Scenario) -> bool {
    let Ok(ds) = Dataset::open_dir(dir) else {
        return false;
    };
    let p = ds.card.extra.get("provenance");
    let field = |k: &str| p.and_then(|p| p.get(k)).and_then(|v| v.as_str());
    field("scenario_sha256") == Some(sc.sha256.as_str())
        && p.and_then(|p| p.get("seed")).and_then(|v| v.as_u64()) == Some(sc.seed)
        && field("crowdbench_version") == Some(crate::VERSION)
        && p.and_then(|p| p.get("simulator_revision"))
            .and_then(|v| v.as_u64())
            == Some(crate::sim::REVISION)
}

/// Seconds between progress lines of a simulation when no bar is drawn.
const PROGRESS_LINE_S: f64 = 30.0;

/// Runs the simulator on `sc` (a bar on a terminal, a line every half minute otherwise).
pub fn simulate(
    sc: &Scenario,
    progress: &Progress,
) -> Result<(SimOutput, f64, f64), PipelineError> {
    let bar = progress.bar(1, &format!("simulating {}", sc.name), "steps");
    let t0 = Instant::now();
    let sim = Simulation::new(sc);
    let setup_s = t0.elapsed().as_secs_f64();
    let started = Instant::now();
    // Without a terminal (a log, CI) a long run still says how far it is, every half minute.
    let mut last_line = Instant::now();
    let run = sim.run(&mut |step, total| {
        if let Some(b) = &bar {
            b.set_length(total);
            b.set_position(step);
        } else if last_line.elapsed().as_secs_f64() >= PROGRESS_LINE_S && total > 0 {
            last_line = Instant::now();
            let el = started.elapsed().as_secs_f64();
            let eta = el * (total - step.min(total)) as f64 / step.max(1) as f64;
            progress.line(format!(
                "simulating {}: step {step} of {total} ({:.0} %), {el:.0} s so far, about {eta:.0} s left",
                sc.name,
                100.0 * step as f64 / total as f64
            ));
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let run = run
        .map_err(|e| PipelineError::from(e).during(format!("simulating {}", sc.path.display())))?;
    let loop_s = started.elapsed().as_secs_f64();
    let output = finish(sc, run)
        .map_err(|e| PipelineError::from(e).during(format!("simulating {}", sc.path.display())))?;
    Ok((output, setup_s, loop_s))
}

/// The scenario's dataset at `dir`: reused when current (and not `fresh`), else simulated and
/// written (atomically).
pub fn ensure_dataset(
    sc: &Scenario,
    dir: &Path,
    fresh: bool,
    progress: &Progress,
) -> Result<(Dataset, SimStatus), PipelineError> {
    if !fresh && is_current(dir, sc) {
        return Ok((Dataset::open_dir(dir)?, SimStatus::Cached));
    }
    if !replaceable(dir) {
        return Err(crate::sim::dataset::WriteError::Occupied {
            path: dir.to_path_buf(),
        }
        .into());
    }
    let (output, setup_s, loop_s) = simulate(sc, progress)?;
    write_dataset(dir, sc, &output)?;
    Ok((
        Dataset::open_dir(dir)?,
        SimStatus::Simulated {
            setup_s,
            loop_s,
            output: Box::new(output),
        },
    ))
}

/// The summary lines `bench simulate` prints for a run.
pub fn summary_lines(
    name: &str,
    s: &RunStats,
    setup_s: f64,
    loop_s: f64,
    out: &SimOutput,
) -> Vec<String> {
    let opt = |x: Option<f64>| x.map_or("n/a".to_string(), |v| format!("{v:.3} m"));
    let mut lines = vec![
        format!(
            "{name}: setup (floor fields) {setup_s:.3} s; loop: {} steps, {} agent-steps in {loop_s:.3} s ({:.0} agent-steps/s, one thread)",
            s.steps,
            s.agent_steps,
            s.agent_steps as f64 / loop_s.max(1e-9)
        ),
        format!(
            "  spawned {}, standing {}, finished {}, stuck {}, in scene at end {}, waiting at origin {}",
            s.spawned, s.standing, s.finished, s.stuck, s.active_at_end, s.waiting_at_end
        ),
        format!(
            "  speed mean {}, min clearance to obstacles {}, obstacle penetrations {}, min pair gap {}, pairwise overlaps {} (tolerance {} m)",
            out.speed
                .mean_m_s
                .map_or("n/a".to_string(), |v| format!("{v:.2} m/s")),
            opt(s.min_clearance_m),
            s.obstacle_penetrations,
            opt(s.min_pair_gap_m),
            s.pairwise_overlaps,
            s.penetration_tol_m
        ),
    ];
    if s.obstacle_push_outs > 0 {
        lines.push(format!(
            "  note: {} bodies sunk into an obstacle by more than {} m were moved out of it (the overlap bound)",
            s.obstacle_push_outs, s.penetration_tol_m
        ));
    }
    if !s.unreachable_flows.is_empty() {
        lines.push(format!(
            "  warning: no walkable route from origin to destination for flows {}",
            s.unreachable_flows.join(", ")
        ));
    }
    lines
}
