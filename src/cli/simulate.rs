//! `bench simulate SCENARIO [--out DIR]`: run a scenario and write its synthetic dataset.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use crate::scenario::load_scenario;
use crate::sim::dataset::{replaceable, write_dataset};
use crate::sim::{Simulation, finish};

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scenario file (scenarios/<name>.json).
    pub scenario: PathBuf,
    /// Output dataset directory [default: datasets/synthetic/<name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(a: SimulateArgs) -> anyhow::Result<ExitCode> {
    let sc = load_scenario(&a.scenario)?;
    let out_dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("datasets/synthetic").join(&sc.name));
    if !replaceable(&out_dir) {
        return Err(super::UsageError(format!(
            "--out {}: exists and is neither empty nor a dataset (no dataset.json); expected a new directory or an earlier dataset to replace",
            out_dir.display()
        ))
        .into());
    }
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(1);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "simulating {msg} [{bar:40}] {pos}/{len} steps ({eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_message(sc.name.clone());
        b
    });
    let t0 = Instant::now();
    let sim = Simulation::new(&sc);
    let setup = t0.elapsed().as_secs_f64();
    let started = Instant::now();
    let run = sim
        .run(&mut |step, total| {
            if let Some(b) = &bar {
                b.set_length(total);
                b.set_position(step);
            }
        })
        .with_context(|| format!("simulating {}", a.scenario.display()))?;
    let secs = started.elapsed().as_secs_f64();
    let out = finish(&sc, run)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    write_dataset(&out_dir, &sc, &out)?;
    let s = &out.stats;
    eprintln!(
        "{}: setup (floor fields) {:.3} s; loop: {} steps, {} agent-steps in {:.3} s ({:.0} agent-steps/s, one thread)",
        sc.name,
        setup,
        s.steps,
        s.agent_steps,
        secs,
        s.agent_steps as f64 / secs.max(1e-9)
    );
    eprintln!(
        "  spawned {}, standing {}, finished {}, stuck {}, in scene at end {}, waiting at origin {}",
        s.spawned, s.standing, s.finished, s.stuck, s.active_at_end, s.waiting_at_end
    );
    let opt = |x: Option<f64>| x.map_or("n/a".to_string(), |v| format!("{v:.3} m"));
    eprintln!(
        "  speed mean {}, min clearance to obstacles {}, obstacle penetrations {}, min pair gap {}, pairwise overlaps {} (tolerance {} m)",
        out.speed
            .mean_m_s
            .map_or("n/a".to_string(), |v| format!("{v:.2} m/s")),
        opt(s.min_clearance_m),
        s.obstacle_penetrations,
        opt(s.min_pair_gap_m),
        s.pairwise_overlaps,
        s.penetration_tol_m
    );
    if !s.unreachable_flows.is_empty() {
        eprintln!(
            "  warning: no walkable route from origin to destination for flows {:?}",
            s.unreachable_flows
        );
    }
    eprintln!(
        "wrote {} ({} rows, {} pedestrians)",
        out_dir.display(),
        out.recording.rows.len(),
        out.recording.num_peds()
    );
    Ok(ExitCode::SUCCESS)
}
