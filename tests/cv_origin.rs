//! The constant-velocity-origin head (`hh_cv`, `hho_cv`): untrained, its deterministic rollout
//! is CVM's, where the paper's head is not; a config written without the field reads as the
//! paper's head, and the paper's head writes no field (its `run.json` bytes are unchanged).

use crowdbench::data::{Protocol, windows_of};
use crowdbench::model::predict::{PredictConfig, predict};
use crowdbench::model::{ForecasterConfig, Head, ModelName, backend, predict_baseline};
use crowdbench::train::{Preset, TrainConfig, TrainOptions, train};

use crate::model_util::{sample_spread_by_step, synthetic_recording, untrained_predictions};
use crate::train::{data, tiny_config};

/// The largest distance between a freshly initialised `model`'s mean rollout and CVM's, over
/// every agent and predicted step of a small synthetic scene (metres).
fn largest_gap_to_cvm(model: ModelName) -> f64 {
    let dev = backend::device();
    let p = Protocol::default();
    let recs = vec![synthetic_recording("cv", 8, 40, 5)];
    let windows = windows_of(&recs, &p);
    assert!(windows.len() >= 4, "{} windows", windows.len());
    let cfg = TrainConfig::preset(Preset::Quick, model).expect("learned");
    let fm = cfg.forecaster.init(&dev);
    let pc = PredictConfig {
        samples: 0,
        threads: 1,
        ..PredictConfig::default()
    };
    let learned = predict(&fm, &cfg.forecaster, &recs, &windows, &p, &pc, &dev).expect("predict");
    let cvm = predict_baseline(ModelName::Cvm, &recs, &windows, &p).expect("cvm");
    assert_eq!(learned.windows.len(), cvm.len());
    let mut gap: f64 = 0.0;
    for (l, c) in learned.windows.iter().zip(&cvm) {
        for (la, ca) in l.mean.iter().zip(&c.mean) {
            assert_eq!(la.len(), ca.len());
            for (x, y) in la.iter().zip(ca) {
                gap = gap.max((x[0] - y[0]).hypot(x[1] - y[1]));
            }
        }
    }
    gap
}

#[test]
fn an_untrained_cv_origin_model_predicts_constant_velocity_and_the_plain_head_does_not() {
    for m in [ModelName::HhCv, ModelName::HhoCv] {
        let gap = largest_gap_to_cvm(m);
        assert!(gap < 1e-4, "{}: {gap} m from CVM", m.name());
    }
    for m in [ModelName::Hh, ModelName::Hho] {
        let gap = largest_gap_to_cvm(m);
        assert!(gap > 0.05, "{}: only {gap} m from CVM", m.name());
    }
}

#[test]
fn the_head_field_is_optional_and_written_only_for_the_cv_origin() {
    let plain = TrainConfig::preset(Preset::Quick, ModelName::Hho).expect("learned");
    let cv = TrainConfig::preset(Preset::Quick, ModelName::HhoCv).expect("learned");
    assert_eq!(plain.forecaster.head, Head::Displacement);
    assert_eq!(cv.forecaster.head, Head::CvOrigin);
    // The same network otherwise: same sizes, same seed.
    let same = ForecasterConfig {
        head: Head::Displacement,
        ..cv.forecaster.clone()
    };
    assert_eq!(same, plain.forecaster);
    let plain_json = serde_json::to_value(&plain.forecaster).expect("json");
    assert!(plain_json.get("head").is_none(), "{plain_json}");
    let old: ForecasterConfig = serde_json::from_value(plain_json).expect("no head field");
    assert_eq!(old.head, Head::Displacement);
    let cv_json = serde_json::to_value(&cv).expect("json");
    assert_eq!(cv_json["forecaster"]["head"], "cv_origin");
    assert_eq!(cv_json["model"], "hho_cv");
    let back: TrainConfig = serde_json::from_value(cv_json).expect("read back");
    assert_eq!(back, cv);
}

#[test]
fn bench_knows_the_cv_origin_models_by_name() {
    // A learned model without a checkpoint is refused as bad usage (exit 2), by its own name.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bench"))
        .args(["eval", "--model", "hho_cv"])
        .output()
        .expect("run bench");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("`hho_cv` is a learned model"), "{err}");
}

#[test]
fn a_cv_origin_model_trains_and_its_run_loads() {
    let (tr, va) = data();
    let cfg = tiny_config(ModelName::HhoCv);
    let dir = tempfile::tempdir().expect("tempdir");
    let run = dir.path().join("run");
    let out = train(&cfg, &tr, &va, &run, &TrainOptions::default()).expect("trains");
    assert_eq!(out.state.epochs_done, cfg.epochs);
    assert!(out.state.history.iter().all(|h| h.train_nll.is_finite()));
    let (info, m) = crowdbench::train::open_run(&run, &backend::device()).expect("open");
    assert_eq!(info.config.forecaster.head, Head::CvOrigin);
    assert!(m.cv_origin);
}

/// Per step `k`, the mean over every agent and sample of the squared distance between a sampled
/// rollout of a freshly initialised `model` and CVM.
fn sampled_spread_by_step(model: ModelName) -> Vec<f64> {
    let pc = PredictConfig {
        samples: 20,
        best_of: 20,
        threads: 1,
        ..PredictConfig::default()
    };
    let (learned, recs, windows) = untrained_predictions(model, &pc);
    let p = Protocol::default();
    let cvm = predict_baseline(ModelName::Cvm, &recs, &windows, &p).expect("cvm");
    let reference: Vec<_> = cvm.into_iter().map(|c| c.mean).collect();
    sample_spread_by_step(&learned.windows, &reference)
}

#[test]
fn sampling_noise_of_a_cv_origin_head_is_integrated_once() {
    // Untrained, the head's mean output is zero, so every step's mean is the last observed
    // displacement and a sampled rollout is CVM plus a sum of independent draws: the spread
    // after 12 steps is about 12 times the first step's (if the sampled displacement were the
    // origin of the next mean, the velocity would random-walk: about 650 times).
    for m in [ModelName::HhCv, ModelName::HhoCv] {
        let spread = sampled_spread_by_step(m);
        let ratio = spread[11] / spread[0];
        assert!(ratio > 3.0 && ratio < 40.0, "{}: ratio {ratio}", m.name());
    }
}
