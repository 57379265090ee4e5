//! One simulation step of the plaza stress scenes (N = 50, 200, 1000), one thread.
//!
//! `cargo bench --bench sim_step`. Each timed step is `Simulation::step` (social force for every
//! agent + the rapier2d step + removals and arrivals) within the scenario's own 10 s episode:
//! after 250 steps the simulation is rebuilt from the scenario (outside the timing), so the
//! population stays what the scenario describes instead of drifting over a long benchmark.
//! The throughput is in agent-steps: the mean number of agents per step over one episode.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use crowdbench::scenario::{Scenario, load_scenario};
use crowdbench::sim::Simulation;

fn plaza(n: usize) -> Scenario {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/stress/plaza_n{n}.json"));
    match load_scenario(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

const EPISODE: u64 = 250;

fn step(sim: &mut Simulation) {
    if let Err(e) = sim.step() {
        panic!("{e}");
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("sim_step");
    for n in [50usize, 200, 1000] {
        let sc = plaza(n);
        let mut sim = Simulation::new(&sc);
        let mut agents = 0;
        for _ in 0..EPISODE {
            agents += sim.num_agents() as u64;
            step(&mut sim);
        }
        let mean = agents / EPISODE;
        println!("plaza_n{n}: {mean} agents per step on average over the 10 s episode");
        g.throughput(Throughput::Elements(mean));
        let mut sim = Simulation::new(&sc);
        let mut done = 0;
        g.bench_function(format!("plaza_n{n}"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    if done == EPISODE {
                        sim = Simulation::new(&sc);
                        done = 0;
                    }
                    let t = Instant::now();
                    step(&mut sim);
                    total += t.elapsed();
                    done += 1;
                    black_box(sim.num_agents());
                }
                total
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
