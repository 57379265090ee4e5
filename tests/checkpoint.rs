//! Checkpoint bytes: the same seed writes the same `.bpk` files (parameter ids come from the
//! seed and the module path), a resumed run ends with the same bytes, and a checkpoint saved
//! with burn's random ids (before this rule) still loads. (`state.json` holds timings.)

use burn::module::{Module, ModuleMapper, Param, ParamId};
use burn::tensor::Tensor;
use crowdbench::model::param_ids::ids_of;
use crowdbench::model::{ModelName, backend};
use crowdbench::pipeline::Predictor;
use crowdbench::train::checkpoint::load_model;
use crowdbench::train::{TrainOptions, train};

use crate::train::{data, tiny_config};

fn bytes(run: &std::path::Path, file: &str) -> Vec<u8> {
    std::fs::read(run.join(file)).unwrap_or_else(|e| panic!("{}: {e}", run.join(file).display()))
}

fn weights_sha(run: &std::path::Path) -> String {
    match Predictor::open(run).expect("open run") {
        Predictor::Learned(c) => c.weights_sha256,
        other => panic!("{} is not one checkpoint", other.label()),
    }
}

#[test]
fn same_seed_writes_byte_identical_checkpoints_and_resume_too() {
    let (tr, va) = data();
    let cfg = tiny_config(ModelName::Hho);
    let dir = tempfile::tempdir().expect("tempdir");
    let (a, b, c) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("c"),
    );
    let opts = TrainOptions::default();
    train(&cfg, &tr, &va, &a, &opts).expect("train a");
    train(&cfg, &tr, &va, &b, &opts).expect("train b");
    // Not `optimizer.bpk`: burn 0.22 writes the Adam state's tensors in the order of a hash map,
    // so its bytes can still differ between same-seed runs.
    for f in ["last/model.bpk", "best/model.bpk", "run.json"] {
        assert!(
            bytes(&a, f) == bytes(&b, f),
            "{f} differs between same-seed runs"
        );
    }
    assert_eq!(weights_sha(&a), weights_sha(&b));
    // Interrupted after one epoch, then resumed: the resumed checkpoint loads its saved ids and
    // ends with the uninterrupted run's bytes.
    let stop = TrainOptions {
        stop_after_epochs: Some(1),
        ..TrainOptions::default()
    };
    train(&cfg, &tr, &va, &c, &stop).expect("train c, 1 epoch");
    assert!(bytes(&a, "last/model.bpk") != bytes(&c, "last/model.bpk"));
    let resume = TrainOptions {
        resume: true,
        ..TrainOptions::default()
    };
    train(&cfg, &tr, &va, &c, &resume).expect("resume c");
    assert!(bytes(&a, "last/model.bpk") == bytes(&c, "last/model.bpk"));
    assert_eq!(weights_sha(&a), weights_sha(&c));
}

#[test]
fn parameter_ids_follow_the_seed_and_the_path() {
    let dev = backend::device();
    let cfg = tiny_config(ModelName::Hho).forecaster;
    let ids = ids_of(&cfg.init(&dev));
    assert_eq!(ids, ids_of(&cfg.init(&dev)), "same seed, same ids");
    assert!(ids.iter().any(|(p, _)| p == "head.weight"), "{ids:?}");
    let distinct: std::collections::BTreeSet<_> = ids.iter().map(|(_, id)| *id).collect();
    assert_eq!(distinct.len(), ids.len(), "one id per parameter");
    let mut other = cfg.clone();
    other.seed += 1;
    let other_ids = ids_of(&other.init(&dev));
    assert!(
        ids.iter()
            .zip(&other_ids)
            .all(|(x, y)| x.0 == y.0 && x.1 != y.1)
    );
}

/// Gives every parameter a fresh random id, as burn did before ids were derived from the seed.
struct RandomIds;

impl ModuleMapper for RandomIds {
    fn map_float<const D: usize>(&mut self, mut param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        param.id = ParamId::new();
        param
    }
}

#[test]
fn a_checkpoint_with_random_ids_still_loads() {
    let dev = backend::device();
    let cfg = tiny_config(ModelName::Hh);
    let old = cfg.forecaster.init(&dev).map(&mut RandomIds);
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("model.bpk");
    old.clone().save_file(&path).expect("save");
    let loaded = load_model(dir.path(), &cfg, None, &dev).expect("an old checkpoint loads");
    // burn keeps the saved ids (the optimizer state of an old run is keyed by them).
    assert_eq!(ids_of(&loaded), ids_of(&old));
    let vals = |m: &crowdbench::model::Forecaster| {
        let mut v = Vec::new();
        struct Vals<'a>(&'a mut Vec<u32>);
        impl burn::module::ModuleVisitor for Vals<'_> {
            fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
                let x = param.val().try_into_vec_as::<f32>().expect("readable");
                self.0.extend(x.into_iter().map(f32::to_bits));
            }
        }
        m.visit(&mut Vals(&mut v));
        v
    };
    assert_eq!(vals(&loaded), vals(&old));
}
