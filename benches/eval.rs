//! Benchmarks of the evaluation stage: obstacle-collision scoring on the zara obstacles
//! (trajectories per second) and the whole `bench eval --model cvm` pipeline over the five
//! ETH/UCY scenes (load, windows, predict, score).
//!
//! Run: `cargo bench --bench eval`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use crowdbench::data::{Dataset, Part, Protocol, windows_of};
use crowdbench::eval::metrics::path_hits_obstacles;
use crowdbench::eval::{MetricConfig, score};
use crowdbench::geometry::Point;
use crowdbench::model::{ModelName, predict_baseline};

fn dataset() -> Dataset {
    Dataset::open(concat!(env!("CARGO_MANIFEST_DIR"), "/datasets/eth_ucy")).expect("eth_ucy")
}

fn obstacle_scoring(c: &mut Criterion) {
    let ds = dataset();
    let recs = ds.load("zara1", Part::Test).expect("zara1");
    let protocol = Protocol::default();
    let windows = windows_of(&recs, &protocol);
    let preds = predict_baseline(ModelName::Cvm, &recs, &windows, &protocol).expect("a baseline");
    let obstacles = &recs[0].obstacles;
    let bounds: Vec<[f64; 4]> = obstacles.iter().map(|o| o.bounds()).collect();
    let paths: Vec<Vec<Point>> = windows
        .iter()
        .zip(&preds)
        .flat_map(|(w, p)| {
            w.agents.iter().zip(&p.mean).map(|(a, m)| {
                std::iter::once(a.xy[protocol.obs - 1])
                    .chain(m.iter().copied())
                    .collect()
            })
        })
        .collect();
    let mut g = c.benchmark_group("obstacle_collision");
    g.throughput(Throughput::Elements(paths.len() as u64));
    g.bench_function("zara1_cvm_trajectories", |b| {
        b.iter(|| {
            paths
                .iter()
                .filter(|p| path_hits_obstacles(p, obstacles, &bounds, 0.2))
                .count()
        })
    });
    g.finish();
}

fn eval_cvm_five_scenes(c: &mut Criterion) {
    let ds = dataset();
    let cfg = MetricConfig::default();
    let mut g = c.benchmark_group("eval");
    g.sample_size(10);
    g.bench_function("cvm_eth_ucy_5_scenes", |b| {
        b.iter(|| {
            let mut agents = 0;
            for scene in ds.scenes() {
                let recs = ds.load(&scene, Part::Test).expect("load");
                let windows = windows_of(&recs, &cfg.protocol);
                let preds = predict_baseline(ModelName::Cvm, &recs, &windows, &cfg.protocol)
                    .expect("a baseline");
                agents += score(&recs, &windows, &preds, &cfg).agents;
            }
            agents
        })
    });
    g.finish();
}

criterion_group!(benches, obstacle_scoring, eval_cvm_five_scenes);
criterion_main!(benches);
