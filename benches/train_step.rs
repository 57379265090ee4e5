//! One training step of H-H-O at the `default` preset: forward over 19 frames, teacher-forced
//! NLL, backward, global-norm clipping, Adam. A batch of 8 synthetic windows of 10 pedestrians
//! and 3 obstacles, in one pass (`…_8x10_…`) and in 2 data-parallel shards on 2 threads
//! (`…_8x10_2shards_…`, `train::shards`; on 1 thread: `…_2shards_1thread_…`). `cargo bench --bench train_step` (add `--no-default-features --features
//! ndarray` for the ndarray backend).

use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Tensor, TensorData};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use crowdbench::data::{AgentTrack, Protocol, Recording, Window};
use crowdbench::geometry::{Geometry, Obstacle, ObstacleKind};
use crowdbench::model::batch::{Batch, GraphWindow, batch_data};
use crowdbench::model::forecaster::gaussian_nll;
use crowdbench::model::{ModelName, backend};
use crowdbench::train::shards::{ShardInputs, batch_gradient};
use crowdbench::train::{Preset, TrainConfig, clip_global_norm};

fn window(n: usize, shift: f64) -> Window {
    Window {
        recording: 0,
        frames: (0..20).map(|f| f * 10).collect(),
        agents: (0..n)
            .map(|i| AgentTrack {
                ped: i as i64,
                xy: (0..20)
                    .map(|t| {
                        let t = t as f64;
                        let dir = if i % 2 == 0 { 1.0 } else { -1.0 };
                        [
                            shift + dir * 0.45 * t,
                            i as f64 * 0.8 + 0.2 * (0.2 * t).sin(),
                        ]
                    })
                    .collect(),
            })
            .collect(),
        others: Vec::new(),
    }
}

fn bench(c: &mut Criterion) {
    let p = Protocol::default();
    let mut rec = Recording::new("bench".into(), 10, 0.4, Vec::new());
    rec.obstacles = (0..3)
        .map(|k| {
            Obstacle::new(
                ObstacleKind::Tree,
                format!("tree{k}"),
                Geometry::Disc {
                    center: [2.0 + 3.0 * k as f64, 4.0],
                    radius_m: 0.4,
                },
                None,
            )
        })
        .collect();
    let recs = [rec];
    let windows: Vec<Window> = (0..8).map(|k| window(10, k as f64 * 0.1)).collect();
    let cfg = TrainConfig::preset(Preset::Default, ModelName::Hho).expect("learned");
    let dev = backend::train_device();
    let gws: Vec<_> = windows
        .iter()
        .map(|w| GraphWindow::new(w, &recs, &p, p.len(), 0.5).expect("finite"))
        .collect();
    let data = batch_data(&gws, true, cfg.forecaster.lambda_m, &p, p.len(), true);
    let mut model = Some(cfg.forecaster.init(&dev));
    let mut optim = AdamConfig::new().with_epsilon(1e-8).init();
    let mut g = c.benchmark_group("train_step");
    g.throughput(Throughput::Elements(windows.len() as u64));
    g.sample_size(20);
    g.bench_function(format!("hho_default_8x10_{}", backend::BACKEND), |b| {
        b.iter(|| {
            let m = model.take().expect("model");
            let batch = Batch::new(&data, &dev);
            let target = batch.target.clone().expect("target");
            let mask = Tensor::<1>::from_data(
                TensorData::new(data.agent_mask.clone(), [data.agent_mask.len()]),
                &dev,
            );
            let loss = gaussian_nll(m.forward(&batch, p.pred, &dev), target, mask);
            let mut grads = GradientsParams::from_grads(loss.backward(), &m);
            clip_global_norm(&m, &mut grads, 10.0);
            model = Some(optim.step(1e-3, m, grads));
        })
    });
    let angles = vec![0.5; windows.len()];
    let free = vec![false; windows.len()];
    let inputs = ShardInputs {
        windows: &windows,
        recs: &recs,
        angles: &angles,
        free: &free,
        obstacles: true,
        lambda_m: cfg.forecaster.lambda_m,
        displacement_loss: cfg.displacement_loss,
        obstacle_loss: cfg.obstacle_loss,
        protocol: &p,
        device: &dev,
    };
    let idx: Vec<usize> = (0..windows.len()).collect();
    for (threads, tag) in [(2, "2shards"), (1, "2shards_1thread")] {
        g.bench_function(
            format!("hho_default_8x10_{tag}_{}", backend::BACKEND),
            |b| {
                b.iter(|| {
                    let m = model.take().expect("model");
                    let step = batch_gradient(&m, &idx, 2, threads, &inputs)
                        .expect("finite")
                        .expect("a batch with agents");
                    let mut grads = step.grads;
                    clip_global_norm(&m, &mut grads, 10.0);
                    model = Some(optim.step(1e-3, m, grads));
                })
            },
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
