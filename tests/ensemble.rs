//! Seed ensembles (`bench eval --checkpoint A --checkpoint B`, `bench table --members K`): the
//! members must be one model and config at different seeds, and the ensemble's point
//! prediction is the mean of theirs.

use crowdbench::data::{Part, Protocol, WindowSet, windows::windows_of};
use crowdbench::eval::MetricConfig;
use crowdbench::model::ModelName;
use crowdbench::pipeline::{EvalSettings, Predictor, evaluate};
use crowdbench::train::{Preset, TrainOptions, train};

use crate::train::{data, tiny_config};

fn trained(model: ModelName, seed: u64, dir: &std::path::Path) -> std::path::PathBuf {
    let (tr, va) = data();
    let mut cfg = tiny_config(model);
    cfg.seed = seed;
    cfg.forecaster.seed = seed;
    let run = dir.join(format!("{}_{seed}", model.name()));
    train(&cfg, &tr, &va, &run, &TrainOptions::default()).expect("train");
    run
}

#[test]
fn an_ensemble_predicts_the_mean_of_its_members_and_refuses_mismatched_runs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let a = trained(ModelName::HhCv, 1, dir.path());
    let b = trained(ModelName::HhCv, 2, dir.path());
    let (_, val) = data();
    let protocol = Protocol::default();
    let windows = windows_of(&val, &protocol);
    assert!(!windows.is_empty());
    let set = WindowSet {
        dataset: "tiny".into(),
        dataset_root: dir.path().to_path_buf(),
        scene: "a".into(),
        part: Part::Val,
        protocol,
        windows_available: windows.len(),
        recordings: val,
        windows,
    };
    let cfg = MetricConfig::default();
    let settings = EvalSettings::for_preset(Preset::Quick, 0);
    let score = |p: &Predictor| evaluate(p, &set, &cfg, &settings, 1).expect("evaluate");
    let (ea, eb) = (
        score(&Predictor::open(&a).unwrap()),
        score(&Predictor::open(&b).unwrap()),
    );
    let ensemble = Predictor::open_ensemble(&[a.clone(), b.clone()]).expect("ensemble");
    assert_eq!(ensemble.label(), "hh_cv_x2");
    let e = score(&ensemble);
    assert_eq!(e.row.model, "hh_cv_x2");
    let mut steps = 0;
    for (w, window) in e.means.iter().enumerate() {
        for (i, agent) in window.iter().enumerate() {
            for (t, p) in agent.iter().enumerate() {
                for (c, &got) in p.iter().enumerate() {
                    let mean = (ea.means[w][i][t][c] + eb.means[w][i][t][c]) / 2.0;
                    assert!((got - mean).abs() < 1e-12, "window {w} agent {i} step {t}");
                }
                steps += 1;
            }
        }
    }
    assert!(steps > 0);
    // The two seeds predict differently, so the ensemble is neither member.
    assert_ne!(ea.means, eb.means);
    assert!(e.row.paper_ade_m.is_some() && e.row.min_ade_m.is_some());
    assert_eq!(e.row.nll_nats, None, "a mixture's NLL is not reported");
    // The digest names both members: an ensemble's evaluation is cached apart from each's.
    let (pa, pe) = (Predictor::open(&a).unwrap().digest(), ensemble.digest());
    assert!(pe.contains(&pa) && pe != pa);

    let again = Predictor::open_ensemble(&[a.clone(), a.clone()]).unwrap_err();
    assert!(again.to_string().contains("seed 1 again"), "{again}");
    let other = trained(ModelName::Hh, 3, dir.path());
    let mixed = Predictor::open_ensemble(&[a, other]).unwrap_err();
    assert!(
        mixed.to_string().contains("differs")
            && mixed
                .to_string()
                .contains(r#"config.model: "hh" against "hh_cv""#),
        "{mixed}"
    );
}
