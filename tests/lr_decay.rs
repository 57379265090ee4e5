//! The learning rate's cosine decay (`TrainConfig::lr_decay_to`): resumable and used.

use crowdbench::model::ModelName;
use crowdbench::train::{TrainConfig, TrainOptions, train};

use crate::train::{data, tiny_config, train_one_epoch_then_resume, weights};

/// The learning rate's cosine decay depends on the epoch and batch only, so an interrupted
/// run resumes to the weights of an uninterrupted one; and it is used (other weights than at
/// the constant rate).
#[test]
fn lr_decay_resumes_to_the_same_weights_and_changes_them() {
    let (tr, va) = data();
    let mut cfg = tiny_config(ModelName::Hh);
    cfg.lr_decay_to = Some(0.1);
    let dir = tempfile::tempdir().expect("tempdir");
    let (a, c, k) = (
        dir.path().join("a"),
        dir.path().join("c"),
        dir.path().join("k"),
    );
    train(&cfg, &tr, &va, &a, &TrainOptions::default()).expect("train a");
    train_one_epoch_then_resume(&cfg, &tr, &va, &c);
    assert_eq!(
        weights(&a),
        weights(&c),
        "resumed with the decay: same weights"
    );
    let constant = TrainConfig {
        lr_decay_to: None,
        ..cfg.clone()
    };
    train(&constant, &tr, &va, &k, &TrainOptions::default()).expect("train k");
    assert_ne!(weights(&a), weights(&k), "the decay changes the steps");
}
