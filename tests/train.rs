//! Training: the loss falls on one batch, runs are bit-identical, resume equals an uninterrupted
//! run, NaN input is refused before training.

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Tensor, TensorData};
use crowdbench::data::{Protocol, Recording, windows_of};
use crowdbench::model::batch::{Batch, GraphWindow, batch_data};
use crowdbench::model::forecaster::gaussian_nll;
use crowdbench::model::{ModelName, backend};
use crowdbench::train::{Preset, TrainConfig, TrainError, TrainOptions, clip_global_norm, train};

use crate::model_util::synthetic_recording;

pub fn tiny_config(model: ModelName) -> TrainConfig {
    let mut cfg = TrainConfig::preset(Preset::Quick, model).expect("learned");
    cfg.epochs = 2;
    cfg.train_windows_per_epoch = Some(12);
    cfg.val_windows = Some(4);
    cfg.batch_size = 4;
    cfg
}

/// Trains `cfg` into `run` in two sessions: one epoch, then `--resume` to the end.
pub fn train_one_epoch_then_resume(
    cfg: &TrainConfig,
    train_recs: &[Recording],
    val_recs: &[Recording],
    run: &std::path::Path,
) {
    let stop = TrainOptions {
        stop_after_epochs: Some(1),
        ..TrainOptions::default()
    };
    train(cfg, train_recs, val_recs, run, &stop).expect("train 1 epoch");
    let resume = TrainOptions {
        resume: true,
        ..TrainOptions::default()
    };
    train(cfg, train_recs, val_recs, run, &resume).expect("resume");
}

/// Trains `cfg` as it is and with `option` applied (a loss term, a schedule), then the latter
/// again in two sessions: the option must change the weights, and the resumed run must end at
/// the uninterrupted one's weights. Returns the `run.json` of the run with the option.
pub fn an_option_changes_the_steps_and_resumes(
    cfg: &TrainConfig,
    option: impl Fn(&mut TrainConfig),
    train_recs: &[Recording],
    val_recs: &[Recording],
) -> serde_json::Value {
    let dir = tempfile::tempdir().expect("tempdir");
    let (plain, with, resumed) = (
        dir.path().join("plain"),
        dir.path().join("with"),
        dir.path().join("resumed"),
    );
    train(cfg, train_recs, val_recs, &plain, &TrainOptions::default()).expect("train plain");
    let mut cfg = cfg.clone();
    option(&mut cfg);
    train(&cfg, train_recs, val_recs, &with, &TrainOptions::default()).expect("train with");
    assert_ne!(
        weights(&plain),
        weights(&with),
        "the option changes the steps"
    );
    train_one_epoch_then_resume(&cfg, train_recs, val_recs, &resumed);
    assert_eq!(weights(&with), weights(&resumed), "resumed: same weights");
    serde_json::from_str(&std::fs::read_to_string(with.join("run.json")).expect("run.json"))
        .expect("json")
}

pub fn data() -> (Vec<Recording>, Vec<Recording>) {
    (
        vec![synthetic_recording("a_train", 10, 40, 1)],
        vec![synthetic_recording("a_val", 6, 30, 2)],
    )
}

#[test]
fn loss_falls_on_one_tiny_batch_with_hidden_8() {
    let dev = backend::train_device();
    let p = Protocol::default();
    let recs = vec![synthetic_recording("one", 6, 30, 3)];
    let windows = windows_of(&recs, &p);
    assert!(windows.len() >= 2, "{} windows", windows.len());
    let gws: Vec<_> = windows[..2]
        .iter()
        .map(|w| GraphWindow::new(w, &recs, &p, p.len(), 0.0).expect("finite"))
        .collect();
    let data = batch_data(&gws, true, 4.0, &p, p.len(), true);
    let cfg = tiny_config(ModelName::Hho);
    assert_eq!(cfg.forecaster.edge_hidden, 8);
    let mut model = cfg.forecaster.init(&dev);
    let mut optim = AdamConfig::new().with_epsilon(1e-8).init();
    let batch = Batch::new(&data, &dev);
    let target = batch.target.clone().expect("target");
    let mask = Tensor::<1>::from_data(
        TensorData::new(data.agent_mask.clone(), [data.agent_mask.len()]),
        &dev,
    );
    let mut losses = Vec::new();
    for _ in 0..40 {
        let out = model.forward(&batch, p.pred, &dev);
        let loss = gaussian_nll(out, target.clone(), mask.clone());
        losses.push(loss.clone().into_scalar::<f32>());
        let mut g = GradientsParams::from_grads(loss.backward(), &model);
        clip_global_norm(&model, &mut g, 10.0);
        model = optim.step(1e-2, model, g);
    }
    let (first, last) = (losses[0], losses[losses.len() - 1]);
    println!("loss {first} → {last}");
    assert!(last < first - 1.0, "loss did not fall: {losses:?}");
}

struct Collect(Vec<f32>);

impl ModuleVisitor for Collect {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        self.0
            .extend(param.val().try_into_vec_as::<f32>().expect("readable"));
    }
}

/// Every weight of the run's last checkpoint, in module order (bit patterns).
pub fn weights(run: &std::path::Path) -> Vec<u32> {
    let info: crowdbench::train::RunInfo =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).expect("run.json"))
            .expect("json");
    let m = crowdbench::train::checkpoint::load_model(
        &run.join("last"),
        &info.config,
        info.input_scale.as_ref(),
        &backend::device(),
    )
    .expect("load");
    let mut c = Collect(Vec::new());
    m.visit(&mut c);
    c.0.into_iter().map(f32::to_bits).collect()
}

#[test]
fn same_seed_gives_bit_identical_weights_and_resume_equals_uninterrupted() {
    let (tr, va) = data();
    let cfg = tiny_config(ModelName::Hho);
    let dir = tempfile::tempdir().expect("tempdir");
    let opts = TrainOptions::default();
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    let c = dir.path().join("c");
    let oa = train(&cfg, &tr, &va, &a, &opts).expect("train a");
    train(&cfg, &tr, &va, &b, &opts).expect("train b");
    assert_eq!(oa.state.epochs_done, 2);
    assert_eq!(
        weights(&a),
        weights(&b),
        "same seed, same machine: same bytes"
    );
    // Interrupted after one epoch, then resumed.
    let stop = TrainOptions {
        stop_after_epochs: Some(1),
        ..TrainOptions::default()
    };
    let oc = train(&cfg, &tr, &va, &c, &stop).expect("train c, 1 epoch");
    assert_eq!(oc.state.epochs_done, 1);
    assert_ne!(weights(&a), weights(&c));
    let again = train(&cfg, &tr, &va, &c, &opts);
    assert!(
        matches!(again, Err(TrainError::Exists { .. })),
        "needs --resume"
    );
    let resume = TrainOptions {
        resume: true,
        ..TrainOptions::default()
    };
    let oc = train(&cfg, &tr, &va, &c, &resume).expect("resume c");
    assert_eq!(oc.state.epochs_done, 2);
    // The loss curve continues as in the uninterrupted run (the first epoch went through JSON).
    assert_eq!(oc.state.history.len(), oa.state.history.len());
    for (x, y) in oa.state.history.iter().zip(&oc.state.history) {
        assert_eq!(x.epoch, y.epoch);
        assert!((x.train_nll - y.train_nll).abs() < 1e-9, "{x:?} vs {y:?}");
        assert!((x.val_ade_m.unwrap_or(0.0) - y.val_ade_m.unwrap_or(0.0)).abs() < 1e-9);
    }
    assert_eq!(
        weights(&a),
        weights(&c),
        "resumed run ends with the same weights"
    );
    assert!(a.join("loss_curve.csv").is_file() && a.join("best").join("model.bpk").is_file());
    // A different config does not resume.
    let mut other = cfg.clone();
    other.lr = 2e-3;
    let err = train(&other, &tr, &va, &c, &resume).expect_err("mismatch");
    assert!(matches!(err, TrainError::Mismatch { .. }), "{err}");
    // The checkpoint loads back into the same module.
    let (_, m) = crowdbench::train::open_run(&a, &backend::device()).expect("open");
    assert!(m.num_params() > 0);
}

/// Every gradient of `grads` for the parameters of `model`, in module order.
fn grads_of(model: &crowdbench::model::Forecaster, grads: &GradientsParams) -> Vec<f32> {
    struct G<'a>(&'a GradientsParams, Vec<f32>);
    impl ModuleVisitor for G<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let g = self
                .0
                .get::<D>(param.id)
                .expect("every parameter has a gradient");
            self.1.extend(g.try_into_vec_as::<f32>().expect("readable"));
        }
    }
    let mut v = G(grads, Vec::new());
    model.visit(&mut v);
    v.1
}

#[test]
fn shards_give_the_one_pass_gradient_and_weights_independent_of_threads() {
    use crowdbench::train::shards::{ShardInputs, batch_gradient};
    let (tr, va) = data();
    let p = Protocol::default();
    let windows = windows_of(&tr, &p);
    assert!(windows.len() >= 5, "{} windows", windows.len());
    let cfg = tiny_config(ModelName::Hho);
    let dev = backend::train_device();
    let model = cfg.forecaster.init(&dev);
    let angles: Vec<f64> = (0..windows.len()).map(|i| 0.3 * i as f64).collect();
    // Scheduled sampling on some windows, so both training passes are covered.
    let free: Vec<bool> = (0..windows.len()).map(|i| i % 2 == 0).collect();
    let inputs = ShardInputs {
        windows: &windows,
        recs: &tr,
        angles: &angles,
        free: &free,
        obstacles: true,
        lambda_m: cfg.forecaster.lambda_m,
        displacement_loss: cfg.displacement_loss,
        obstacle_loss: cfg.obstacle_loss,
        protocol: &p,
        device: &dev,
    };
    let idx: Vec<usize> = (0..5).collect();
    let one = batch_gradient(&model, &idx, 1, 1, &inputs)
        .unwrap()
        .unwrap();
    let g1 = grads_of(&model, &one.grads);
    for (shards, threads) in [(2, 2), (3, 1), (3, 3)] {
        let k = batch_gradient(&model, &idx, shards, threads, &inputs)
            .unwrap()
            .unwrap();
        assert_eq!(k.agents, one.agents);
        assert!(
            (k.loss - one.loss).abs() < 1e-5,
            "{} vs {}",
            k.loss,
            one.loss
        );
        let gk = grads_of(&model, &k.grads);
        assert_eq!(gk.len(), g1.len());
        let scale = g1.iter().fold(0.0f32, |m, g| m.max(g.abs()));
        let worst = g1
            .iter()
            .zip(&gk)
            .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            worst <= 1e-4 * scale,
            "{shards} shards: gradient off by {worst} (largest {scale})"
        );
    }
    // Whole trainings with 2 shards: the same bytes on 1 and on 2 threads.
    let mut cfg2 = cfg.clone();
    cfg2.shards = 2;
    let dir = tempfile::tempdir().expect("tempdir");
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for (run, threads) in [(&a, 1), (&b, 2)] {
        let opts = TrainOptions {
            threads,
            ..TrainOptions::default()
        };
        train(&cfg2, &tr, &va, run, &opts).expect("sharded training");
    }
    assert_eq!(weights(&a), weights(&b), "threads change nothing");
    assert_eq!(
        std::fs::read(a.join("last/model.bpk")).unwrap(),
        std::fs::read(b.join("last/model.bpk")).unwrap()
    );
}

#[test]
fn nan_in_training_data_is_refused_before_training() {
    let (mut tr, va) = data();
    let row = tr[0]
        .rows
        .iter_mut()
        .find(|r| r.ped == 0 && r.frame == 50)
        .expect("row");
    row.x = f64::NAN;
    let dir = tempfile::tempdir().expect("tempdir");
    let run = dir.path().join("run");
    let err = train(
        &tiny_config(ModelName::Hh),
        &tr,
        &va,
        &run,
        &TrainOptions::default(),
    )
    .expect_err("NaN refused");
    assert!(err.to_string().contains("not finite"), "{err}");
    assert!(!run.exists(), "nothing written");
}

#[test]
fn cli_refuses_a_learned_model_without_checkpoint_with_exit_2() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bench"))
        .args(["eval", "--model", "hho"])
        .output()
        .expect("run bench");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("needs a checkpoint"), "{err}");
    let dir = tempfile::tempdir().expect("tempdir");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bench"))
        .args(["eval", "--model", "hho", "--checkpoint"])
        .arg(dir.path())
        .output()
        .expect("run bench");
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_non_finite_loss_stops_training_with_a_clear_message() {
    // A NaN learning rate turns every weight into NaN at the first Adam step, so the second
    // batch's loss is NaN.
    let (tr, va) = data();
    let mut cfg = tiny_config(ModelName::Hh);
    cfg.lr = f64::NAN;
    let dir = tempfile::tempdir().expect("tempdir");
    let run = dir.path().join("run");
    let err = train(&cfg, &tr, &va, &run, &TrainOptions::default()).expect_err("NaN loss");
    let msg = err.to_string();
    assert!(
        matches!(
            err,
            TrainError::NonFiniteLoss {
                epoch: 1,
                batch: 2,
                ..
            }
        ),
        "{msg}"
    );
    assert!(
        msg.contains("loss became NaN") && msg.contains("last good checkpoint"),
        "{msg}"
    );
    assert!(
        !run.join("last").exists(),
        "no checkpoint of NaN weights written"
    );
}

/// Scheduled sampling: without a free window the training pass is the teacher-forced one; a free
/// window is fed its own mean prediction, and each target is the true next position minus the
/// fed position.
#[test]
fn scheduled_sampling_feeds_the_mean_and_targets_the_truth() {
    use crowdbench::train::r#loop::training_forward;
    let dev = backend::device();
    let p = Protocol::default();
    let recs = vec![synthetic_recording("ss", 6, 30, 3)];
    let windows = windows_of(&recs, &p);
    let angle = 0.7;
    let gws: Vec<_> = windows[..2]
        .iter()
        .map(|w| GraphWindow::new(w, &recs, &p, p.len(), angle).expect("finite"))
        .collect();
    let cfg = tiny_config(ModelName::Hho);
    let data = batch_data(&gws, true, 4.0, &p, p.len(), true);
    let batch = Batch::new(&data, &dev);
    let model = cfg.forecaster.init(&dev);
    let vals = |t: Tensor<3>| t.try_into_vec_as::<f32>().expect("readable");
    let run = |free: &[bool]| {
        let (o, t) = training_forward(&model, &gws, &data, &batch, free, 4.0, &p, &dev)
            .expect("forward")
            .expect("targets");
        (vals(o), vals(t))
    };
    let (o_tf, t_tf) = run(&[false, false]);
    assert_eq!(o_tf, vals(model.forward(&batch, p.pred, &dev)));
    assert_eq!(t_tf, vals(batch.target.clone().expect("target")));

    let (o_ss, t_ss) = run(&[true, false]);
    let n = data.dims.n;
    let rows = 2 * n;
    // Step 0 starts from the true last observed position: same output and target.
    assert_eq!(o_ss[..rows * 5], o_tf[..rows * 5]);
    assert_eq!(t_ss[..rows * 2], t_tf[..rows * 2]);
    // Window 1 stays teacher-forced (windows of a batch are separate graphs).
    for s in 0..p.pred {
        let e = (s * rows + n) * 2;
        assert_eq!(t_ss[e..e + 2 * n], t_tf[e..e + 2 * n], "step {s}");
        let r = (s * rows + n) * 5;
        assert_eq!(o_ss[r..r + 5 * n], o_tf[r..r + 5 * n], "step {s}");
    }
    // Window 0, agent 0: target(s) + Σ_{k<s} μ_k = true position(obs + s) − true position(obs − 1),
    // all in the rotated frame.
    let xy = &gws[0].positions[0];
    let mut acc = [0.0f64; 2];
    for s in 0..p.pred {
        let t = p.obs - 1 + s;
        let e = s * rows * 2;
        let want = [
            xy[t + 1][0] - xy[p.obs - 1][0],
            xy[t + 1][1] - xy[p.obs - 1][1],
        ];
        let (sn, cs) = f64::sin_cos(angle);
        let want = [cs * want[0] - sn * want[1], sn * want[0] + cs * want[1]];
        let got = [t_ss[e] as f64 + acc[0], t_ss[e + 1] as f64 + acc[1]];
        assert!(
            (got[0] - want[0]).abs() < 1e-4 && (got[1] - want[1]).abs() < 1e-4,
            "step {s}: {got:?} vs {want:?}"
        );
        let r = s * rows * 5;
        acc[0] += o_ss[r] as f64;
        acc[1] += o_ss[r + 1] as f64;
    }
    // After step 0 the fed window's outputs differ from teacher forcing.
    assert_ne!(o_ss[rows * 5..rows * 5 + 5], o_tf[rows * 5..rows * 5 + 5]);
}

#[test]
fn scheduled_sampling_runs_are_bit_identical() {
    let (tr, va) = data();
    let mut cfg = tiny_config(ModelName::Hh);
    cfg.feed_predicted = 1.0;
    let dir = tempfile::tempdir().expect("tempdir");
    let run = |name: &str| {
        let out = dir.path().join(name);
        let o = train(&cfg, &tr, &va, &out, &TrainOptions::default()).expect("train");
        assert!(o.state.history.iter().all(|h| h.train_nll.is_finite()));
        out
    };
    let (a, b) = (run("a"), run("b"));
    assert_eq!(weights(&a), weights(&b));
}
