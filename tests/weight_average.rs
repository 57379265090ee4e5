//! Weight averaging (`TrainConfig::weight_average`): the average is what is validated and kept
//! as `best`, it is saved beside the weights in `last/` and resumed from there (the same bytes
//! as an uninterrupted run), a missing average is refused, and no preset writes the field.

use crowdbench::model::ModelName;
use crowdbench::train::{Preset, TrainConfig, TrainOptions, train};

use crate::train::{data, tiny_config, train_one_epoch_then_resume};

fn bytes(path: &std::path::Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn the_average_is_kept_as_best_and_resumes_to_the_same_bytes() {
    let (tr, va) = data();
    let mut cfg = tiny_config(ModelName::Hh);
    cfg.weight_average = Some(0.9);
    let dir = tempfile::tempdir().expect("tempdir");
    let (a, b, plain) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("plain"),
    );
    let done = train(&cfg, &tr, &va, &a, &TrainOptions::default()).expect("train a");
    assert_eq!(done.state.epochs_done, 2);
    train_one_epoch_then_resume(&cfg, &tr, &va, &b);
    for file in ["last/model.bpk", "last/average.bpk", "best/model.bpk"] {
        assert_eq!(bytes(&a.join(file)), bytes(&b.join(file)), "{file}");
    }
    // The average is not the weights, and `best` holds an average, not the weights.
    assert_ne!(
        bytes(&a.join("last/model.bpk")),
        bytes(&a.join("last/average.bpk"))
    );
    let best_epoch = done.state.best_epoch.expect("a best epoch");
    if best_epoch == 2 {
        assert_eq!(
            bytes(&a.join("best/model.bpk")),
            bytes(&a.join("last/average.bpk"))
        );
    }
    let digest: serde_json::Value =
        serde_json::from_slice(&bytes(&a.join("last/digest.json"))).expect("json");
    assert!(digest["average_sha256"].is_string(), "{digest}");
    // Without averaging: other validation scores, and no average saved.
    let off = TrainConfig {
        weight_average: None,
        ..cfg.clone()
    };
    let p = train(&off, &tr, &va, &plain, &TrainOptions::default()).expect("train plain");
    assert!(!plain.join("last/average.bpk").exists());
    assert_ne!(
        p.state.history[1].val_ade_m, done.state.history[1].val_ade_m,
        "the average is what is validated"
    );
}

#[test]
fn a_missing_average_is_refused_on_resume_and_no_preset_averages() {
    let (tr, va) = data();
    let mut cfg = tiny_config(ModelName::Hh);
    cfg.weight_average = Some(0.9);
    let dir = tempfile::tempdir().expect("tempdir");
    let run = dir.path().join("run");
    let stop = TrainOptions {
        stop_after_epochs: Some(1),
        ..TrainOptions::default()
    };
    train(&cfg, &tr, &va, &run, &stop).expect("train 1 epoch");
    std::fs::remove_file(run.join("last/average.bpk")).expect("remove");
    let resume = TrainOptions {
        resume: true,
        ..TrainOptions::default()
    };
    let err = train(&cfg, &tr, &va, &run, &resume).expect_err("refused");
    let text = err.to_string();
    assert!(err.is_bad_input(), "{text}");
    assert!(
        text.contains("average.bpk") && text.contains("missing"),
        "{text}"
    );
    for preset in [Preset::Quick, Preset::Default, Preset::Long, Preset::Paper] {
        let c = TrainConfig::preset(preset, ModelName::Hho).expect("learned");
        let v = serde_json::to_value(&c).expect("json");
        assert!(v.get("weight_average").is_none(), "{preset:?}: {v}");
    }
}
