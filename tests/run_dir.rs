//! A training run directory under kills, concurrent writers and tampering: each test is named
//! after what broke before its fix (issue 12, items 2–4).

use std::path::Path;

use crowdbench::data::Recording;
use crowdbench::model::{ModelName, backend};
use crowdbench::train::{Preset, TrainConfig, TrainError, TrainOptions, open_run, train};

use crate::model_util::synthetic_recording;

/// Above Linux's pid_max: never a live process.
const DEAD: u32 = 4_194_304;

fn cfg(model: ModelName, epochs: usize) -> TrainConfig {
    let mut c = TrainConfig::preset(Preset::Quick, model).expect("learned");
    c.epochs = epochs;
    c.patience = 100;
    c.train_windows_per_epoch = Some(8);
    c.val_windows = Some(4);
    c.batch_size = 4;
    c
}

fn data() -> (Vec<Recording>, Vec<Recording>) {
    (
        vec![synthetic_recording("a_train", 8, 36, 1)],
        vec![synthetic_recording("a_val", 6, 30, 2)],
    )
}

fn resume() -> TrainOptions {
    TrainOptions {
        resume: true,
        ..TrainOptions::default()
    }
}

fn curve_rows(run: &Path) -> usize {
    std::fs::read_to_string(run.join("loss_curve.csv"))
        .unwrap()
        .lines()
        .count()
        - 1
}

#[test]
fn a_second_writer_of_a_run_is_refused_while_the_first_holds_it() {
    // Before: two trainings into one --out both exited 0 and left a mixed run.
    let (tr, va) = data();
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let held = crowdbench::train::lock::lock_run(&run).expect("first writer");
    let err = train(
        &cfg(ModelName::Hh, 1),
        &tr,
        &va,
        &run,
        &TrainOptions::default(),
    )
    .expect_err("second writer");
    assert!(matches!(err, TrainError::Busy { .. }), "{err}");
    assert!(err.to_string().contains(&std::process::id().to_string()));
    assert!(!run.join("run.json").exists(), "nothing written");
    drop(held);
    train(
        &cfg(ModelName::Hh, 1),
        &tr,
        &va,
        &run,
        &TrainOptions::default(),
    )
    .expect("free again");
}

#[test]
fn resume_checks_the_checkpoints_and_rewrites_a_short_curve() {
    let (tr, va) = data();
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let c = cfg(ModelName::Hh, 2);
    train(&c, &tr, &va, &run, &TrainOptions::default()).expect("train");
    assert_eq!(curve_rows(&run), 2);
    // A kill after the last checkpoint, before the curve: the curve is an epoch short.
    let csv = std::fs::read_to_string(run.join("loss_curve.csv")).unwrap();
    let short: Vec<&str> = csv.lines().take(2).collect();
    std::fs::write(run.join("loss_curve.csv"), short.join("\n") + "\n").unwrap();
    // ... and left its temporary file behind.
    let stray = run.join(format!(".loss_curve.csv.{DEAD}.tmp"));
    std::fs::write(&stray, "half").unwrap();
    let o = train(&c, &tr, &va, &run, &resume()).expect("resume a finished run");
    assert_eq!(o.state.epochs_done, 2);
    assert_eq!(
        curve_rows(&run),
        2,
        "the curve is rewritten from the checkpoint"
    );
    assert!(!stray.exists(), "a dead writer's temporary file is removed");

    // A kill between the two renames of a checkpoint: `last` moved aside, not yet replaced.
    std::fs::rename(run.join("last"), run.join(format!(".last.old-{DEAD}"))).unwrap();
    let o = train(&c, &tr, &va, &run, &resume()).expect("resume after a half swap");
    assert_eq!(o.state.epochs_done, 2, "the moved-aside checkpoint is used");
    assert!(run.join("last/model.bpk").is_file());

    // A truncated best/model.bpk: resume and evaluation refuse it, naming the file.
    let best = run.join("best/model.bpk");
    let bytes = std::fs::read(&best).unwrap();
    std::fs::write(&best, &bytes[..bytes.len() / 2]).unwrap();
    let err = train(&c, &tr, &va, &run, &resume()).expect_err("truncated best");
    assert!(matches!(err, TrainError::Corrupt { .. }), "{err}");
    assert!(err.to_string().contains("best/model.bpk"), "{err}");
    let err = open_run(&run, &backend::device()).expect_err("eval refuses it too");
    assert!(err.is_bad_input(), "{err}");
    std::fs::write(&best, &bytes).unwrap();
    open_run(&run, &backend::device()).expect("restored");
}

#[test]
fn a_checkpoint_of_another_model_or_no_run_json_is_refused() {
    let (tr, va) = data();
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("hh"), dir.path().join("srnn"));
    train(
        &cfg(ModelName::Hh, 1),
        &tr,
        &va,
        &a,
        &TrainOptions::default(),
    )
    .expect("hh");
    train(
        &cfg(ModelName::Srnn, 1),
        &tr,
        &va,
        &b,
        &TrainOptions::default(),
    )
    .expect("srnn");
    // Swap hh's best checkpoint into the srnn run.
    std::fs::remove_dir_all(b.join("best")).unwrap();
    std::fs::create_dir(b.join("best")).unwrap();
    for f in ["model.bpk", "state.json", "digest.json"] {
        std::fs::copy(a.join("best").join(f), b.join("best").join(f)).unwrap();
    }
    let err = open_run(&b, &backend::device()).expect_err("another model's weights");
    assert!(err.to_string().contains("another config"), "{err}");
    // Before: --resume without run.json silently trained from scratch.
    let c = dir.path().join("empty");
    std::fs::create_dir(&c).unwrap();
    let err = train(&cfg(ModelName::Hh, 1), &tr, &va, &c, &resume()).expect_err("no run.json");
    assert!(matches!(err, TrainError::NothingToResume { .. }), "{err}");
    assert!(err.is_bad_input());
}

/// Before runs recorded the training code's revision, a run trained by an older trainer (the
/// epoch fill changed what small sets train on) was reused as current, and resumed.
#[test]
fn a_run_of_another_training_revision_is_neither_reused_nor_resumed() {
    use crowdbench::pipeline::job::{RunStatus, TrainData, TrainJob};
    use crowdbench::pipeline::progress::Progress;
    let (tr, va) = data();
    let dir = tempfile::tempdir().unwrap();
    let job = TrainJob {
        data: TrainData::Recordings {
            name: "tiny".into(),
            train: tr.clone(),
            val: va.clone(),
        },
        scene: "a".into(),
        model: ModelName::Hh,
        preset: Preset::Quick,
        runs: dir.path().to_path_buf(),
        fresh: false,
        seed: None,
        match_agents: None,
        augment: Vec::new(),
    };
    let quiet = Progress::new(false);
    let first = job.ensure(&quiet).expect("train");
    assert_eq!(first.status, RunStatus::Trained);
    assert_eq!(first.info.training_revision, crowdbench::train::REVISION);
    assert_eq!(job.ensure(&quiet).expect("reuse").status, RunStatus::Reused);

    // The same run as an older build wrote it: no `training_revision` in run.json.
    let info = first.dir.join("run.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&info).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("training_revision");
    std::fs::write(&info, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let old_bytes = std::fs::read(&info).unwrap();

    let c = TrainConfig::preset(Preset::Quick, ModelName::Hh).unwrap();
    let err = train(&c, &tr, &va, &first.dir, &resume()).expect_err("resume the old run");
    assert!(matches!(err, TrainError::Mismatch { .. }), "{err}");
    assert!(err.to_string().contains("training revision"), "{err}");
    assert!(err.is_bad_input());

    let again = job.ensure(&quiet).expect("train beside the old run");
    assert_eq!(again.status, RunStatus::Trained);
    assert_ne!(again.dir, first.dir, "the old run is not overwritten");
    assert_eq!(
        std::fs::read(&info).unwrap(),
        old_bytes,
        "the old run is kept"
    );
    assert_eq!(
        std::fs::read(again.dir.join("best/model.bpk")).unwrap(),
        std::fs::read(first.dir.join("best/model.bpk")).unwrap(),
        "the same code retrains the same weights"
    );
    assert_eq!(job.ensure(&quiet).expect("reuse").dir, again.dir);
}
