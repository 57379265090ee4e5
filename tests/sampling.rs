//! The two ways of drawing sampled rollouts ([`Sampling`]): around the mean rollout the mean is
//! the same and the sampling noise is not integrated over the steps; both are deterministic in
//! the seed; an unknown name is refused.

use crowdbench::data::{Protocol, windows_of};
use crowdbench::model::predict::{PredictConfig, Predictions, Sampling, predict};
use crowdbench::model::{ModelName, backend};
use crowdbench::train::{Preset, TrainConfig};

use crate::model_util::synthetic_recording;

/// A freshly initialised `model`'s predictions of a small synthetic scene, 20 samples.
fn predictions(model: ModelName, sampling: Sampling, seed: u64) -> Predictions {
    let dev = backend::device();
    let p = Protocol::default();
    let recs = vec![synthetic_recording("s", 8, 40, 5)];
    let windows = windows_of(&recs, &p);
    let cfg = TrainConfig::preset(Preset::Quick, model).expect("learned");
    let fm = cfg.forecaster.init(&dev);
    let pc = PredictConfig {
        samples: 20,
        best_of: 20,
        sampling,
        seed,
        threads: 1,
        ..PredictConfig::default()
    };
    predict(&fm, &cfg.forecaster, &recs, &windows, &p, &pc, &dev).expect("predict")
}

/// Per step, the mean squared distance of the samples from the mean rollout.
fn spread_by_step(p: &Predictions) -> Vec<f64> {
    let mut sum = [0.0; 12];
    let mut count = 0usize;
    for w in &p.windows {
        for (agent, mean) in w.samples.as_ref().expect("samples").iter().zip(&w.mean) {
            for s in agent {
                for (k, (x, y)) in s.iter().zip(mean).enumerate() {
                    sum[k] += (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2);
                }
                count += 1;
            }
        }
    }
    sum.iter().map(|s| s / count as f64).collect()
}

#[test]
fn around_the_mean_the_mean_rollout_is_unchanged_and_the_noise_is_not_integrated() {
    for m in [ModelName::Hho, ModelName::HhCv] {
        let seq = predictions(m, Sampling::Sequential, 0);
        let around = predictions(m, Sampling::AroundMean, 0);
        for (a, b) in seq.windows.iter().zip(&around.windows) {
            assert_eq!(a.mean, b.mean, "{}", m.name());
            assert_ne!(a.samples, b.samples, "{}", m.name());
        }
        assert!(around.paper_ade_m.is_some_and(f64::is_finite));
        // Sequential draws add up over the steps (the spread after 12 steps is several times
        // the first step's); around the mean, each step's spread is that step's predicted σ²,
        // which an untrained model keeps about level.
        let s = spread_by_step(&seq);
        let a = spread_by_step(&around);
        assert!(s[11] / s[0] > 3.0, "{}: sequential {s:?}", m.name());
        assert!(a[11] / a[0] < 2.0, "{}: around the mean {a:?}", m.name());
    }
}

#[test]
fn samples_around_the_mean_are_the_same_for_the_same_seed() {
    let a = predictions(ModelName::Hho, Sampling::AroundMean, 3);
    let b = predictions(ModelName::Hho, Sampling::AroundMean, 3);
    let c = predictions(ModelName::Hho, Sampling::AroundMean, 4);
    assert_eq!(a, b);
    assert_ne!(a.paper_ade_m, c.paper_ade_m);
}

#[test]
fn an_unknown_sampling_is_refused_as_bad_usage() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bench"))
        .args(["eval", "--model", "cvm", "--sampling", "sideways"])
        .output()
        .expect("run bench");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("'sideways'") && err.contains("around_mean"),
        "{err}"
    );
}
