//! The two ways of drawing sampled rollouts ([`Sampling`]): around the mean rollout the mean is
//! the same and the sampling noise is not integrated over the steps; both are deterministic in
//! the seed; an unknown name is refused.

use crowdbench::model::ModelName;
use crowdbench::model::predict::{PredictConfig, Predictions, Sampling};

use crate::model_util::{sample_spread_by_step, untrained_predictions};

/// A freshly initialised `model`'s predictions of a small synthetic scene, 20 samples.
fn predictions(model: ModelName, sampling: Sampling, seed: u64) -> Predictions {
    let pc = PredictConfig {
        samples: 20,
        best_of: 20,
        sampling,
        seed,
        threads: 1,
        ..PredictConfig::default()
    };
    untrained_predictions(model, &pc).0
}

/// Per step, the mean squared distance of the samples from the mean rollout.
fn spread_by_step(p: &Predictions) -> Vec<f64> {
    let means: Vec<_> = p.windows.iter().map(|w| w.mean.clone()).collect();
    sample_spread_by_step(&p.windows, &means)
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
