//! The graph forecaster: fixed-weight pieces with hand-computed outputs, shapes, obstacle
//! edges, refusal of non-finite input.

use burn::nn::PReluConfig;
use burn::tensor::{Tensor, TensorData};
use crowdbench::data::Protocol;
use crowdbench::model::backend;
use crowdbench::model::batch::{Batch, GraphWindow, batch_data};
use crowdbench::model::forecaster::gaussian_nll;
use crowdbench::model::interaction;
use crowdbench::model::predict::{PredictConfig, predict};
use crowdbench::model::{ModelError, ModelName};
use crowdbench::train::{Preset, TrainConfig};

use crate::model_util::{disc, empty_recording, straight_window};

fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.try_into_vec_as::<f32>().expect("readable tensor")
}

fn close(got: &[f32], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "got {got:?}, want {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert!((*g as f64 - w).abs() < tol, "got {got:?}, want {want:?}");
    }
}

#[test]
fn multinode_attention_matches_hand_computation() {
    let dev = backend::device();
    let prelu = PReluConfig::new().with_alpha(0.2).init(&dev);
    // Two nodes, H = 2. Temporal states, spatial states (the diagonal is padding, masked out).
    let ht = Tensor::<3>::from_data(
        TensorData::new(vec![1.0f32, -1.0, 0.5, 2.0], [1, 2, 2]),
        &dev,
    );
    let hs = Tensor::<4>::from_data(
        TensorData::new(
            vec![9.0f32, 9.0, 2.0, 0.0, -1.0, 1.0, 9.0, 9.0],
            [1, 2, 2, 2],
        ),
        &dev,
    );
    let pm = Tensor::<3>::from_data(
        TensorData::new(vec![0.0f32, 1.0, 1.0, 0.0], [1, 2, 2]),
        &dev,
    );
    let h = interaction::multinode(&prelu, ht, hs, pm, None);
    // Node 0: a_tt = softmax([1, −0.2]) ⊙ [1, −1] = [0.768525, −0.231475];
    //         a_01 = softmax([2, 0]) ⊙ [2, 0] = [1.761594, 0]; mean of the two.
    // Node 1: a_tt = softmax([0.5, 2]) ⊙ [0.5, 2] = [0.091213, 1.635149];
    //         a_10 = softmax([−0.2, 1]) ⊙ [−1, 1] = [−0.231475, 0.768525]; mean of the two.
    close(
        &values(h),
        &[1.265_059_5, -0.115_737_6, -0.070_131_2, 1.201_836_9],
        1e-5,
    );
}

#[test]
fn multinode_counts_obstacle_edges_only_where_masked_in() {
    let dev = backend::device();
    let prelu = PReluConfig::new().with_alpha(0.2).init(&dev);
    let ht = Tensor::<3>::from_data(TensorData::new(vec![1.0f32, -1.0], [1, 1, 2]), &dev);
    let hs = Tensor::<4>::zeros([1, 1, 1, 2], &dev);
    let pm = Tensor::<3>::zeros([1, 1, 1], &dev);
    let ho = Tensor::<4>::from_data(
        TensorData::new(vec![2.0f32, 0.0, 5.0, 5.0], [1, 1, 2, 2]),
        &dev,
    );
    let om = Tensor::<3>::from_data(TensorData::new(vec![1.0f32, 0.0], [1, 1, 2]), &dev);
    let h = interaction::multinode(&prelu, ht, hs, pm, Some((ho, om)));
    // (a_tt + a_o1) / 2 with the same numbers as node 0 above; the second obstacle is masked.
    close(&values(h), &[1.265_059_5, -0.115_737_6], 1e-5);
}

#[test]
fn gaussian_nll_matches_hand_computation() {
    let dev = backend::device();
    // Agent 0: μ = 0, σx = 2, σy = 1, ρ = 0.5, target (1, 1):
    //   log(2π·2·1·√0.75) + z/(2·0.75), z = 1/4 + 1 − 2·0.5·1·1/2 = 0.75 → 2.887183.
    // Agent 1 is padding (mask 0) with values that would dominate otherwise.
    let out = Tensor::<3>::from_data(
        TensorData::new(
            vec![
                0.0f32,
                0.0,
                std::f32::consts::LN_2,
                0.0,
                0.549_306_1,
                50.0,
                50.0,
                -5.0,
                -5.0,
                0.0,
            ],
            [1, 2, 5],
        ),
        &dev,
    );
    let target = Tensor::<3>::from_data(
        TensorData::new(vec![1.0f32, 1.0, 0.0, 0.0], [1, 2, 2]),
        &dev,
    );
    let mask = Tensor::<1>::from_data(TensorData::new(vec![1.0f32, 0.0], [2]), &dev);
    let nll: f32 = gaussian_nll(out, target, mask).into_scalar();
    assert!((nll as f64 - 2.887_183_2).abs() < 1e-5, "nll {nll}");
    // Standard normal at its mean: log 2π.
    let out = Tensor::<3>::zeros([1, 1, 5], &dev);
    let target = Tensor::<3>::zeros([1, 1, 2], &dev);
    let mask = Tensor::<1>::ones([1], &dev);
    let nll: f32 = gaussian_nll(out, target, mask).into_scalar();
    assert!((nll as f64 - 1.837_877).abs() < 1e-5, "nll {nll}");
}

#[test]
fn obstacle_edges_exist_exactly_within_lambda() {
    // One pedestrian standing at the origin; discs whose nearest points are 1.0, 3.9 and 4.1 m
    // away; λ = 4 m.
    let rec = empty_recording(vec![
        disc([1.5, 0.0], 0.5),
        disc([0.0, 4.4], 0.5),
        disc([-4.6, 0.0], 0.5),
    ]);
    let mut w = straight_window(1);
    for p in &mut w.agents[0].xy {
        *p = [0.0, 0.0];
    }
    let recs = [rec];
    let p = Protocol::default();
    let gw = GraphWindow::new(&w, &recs, &p, p.obs, 0.0).expect("finite");
    let d = batch_data(&[gw], true, 4.0, &p, p.obs, false);
    assert_eq!(d.dims.o, 3);
    for s in &d.steps {
        assert_eq!(s.obst_mask, vec![1.0, 1.0, 0.0]);
        close(&s.obst[0..4], &[1.0, 0.0, 0.0, 3.9], 1e-5);
        assert_eq!(&s.obst[4..6], &[0.0, 0.0], "no vector outside λ");
    }
    // Without obstacle edges the batch has no obstacle axis.
    let gw = GraphWindow::new(&w, &recs, &p, p.obs, 0.0).expect("finite");
    assert_eq!(batch_data(&[gw], false, 4.0, &p, p.obs, false).dims.o, 0);
}

#[test]
fn every_model_gives_the_right_shapes_for_1_2_and_n_pedestrians() {
    let dev = backend::device();
    let p = Protocol::default();
    for obstacles in [
        vec![],
        vec![
            disc([3.0, 0.5], 0.3),
            disc([5.0, 2.0], 0.3),
            disc([30.0, 30.0], 1.0),
        ],
    ] {
        let recs = [empty_recording(obstacles)];
        for model in [
            ModelName::Srnn,
            ModelName::SocialAttention,
            ModelName::Hh,
            ModelName::Hho,
        ] {
            let cfg = TrainConfig::preset(Preset::Quick, model).expect("learned");
            let fm = cfg.forecaster.init(&dev);
            for n in [1usize, 2, 5] {
                let windows = vec![straight_window(n), straight_window(n.max(2) - 1)];
                let gws: Vec<_> = windows
                    .iter()
                    .map(|w| GraphWindow::new(w, &recs, &p, p.len(), 0.3).expect("finite"))
                    .collect();
                let data = batch_data(&gws, cfg.forecaster.obstacles, 4.0, &p, p.len(), true);
                let batch = Batch::new(&data, &dev);
                let out = fm.forward(&batch, p.pred, &dev);
                assert_eq!(out.dims(), [12, 2 * n, 5], "{model:?} n={n}");
                assert!(values(out).iter().all(|v| v.is_finite()));
                let pc = PredictConfig {
                    samples: 3,
                    best_of: 2,
                    ..PredictConfig::default()
                };
                let pr =
                    predict(&fm, &cfg.forecaster, &recs, &windows, &p, &pc, &dev).expect("predict");
                assert_eq!(pr.windows.len(), 2);
                for (w, wp) in windows.iter().zip(&pr.windows) {
                    assert_eq!(wp.mean.len(), w.agents.len());
                    assert!(wp.mean.iter().all(|m| m.len() == 12));
                    let s = wp.samples.as_ref().expect("samples");
                    assert!(
                        s.iter()
                            .all(|a| a.len() == 2 && a.iter().all(|k| k.len() == 12))
                    );
                }
                assert!(pr.paper_ade_m.is_some_and(f64::is_finite));
            }
        }
    }
}

#[test]
fn rollout_is_deterministic_for_a_seed() {
    let dev = backend::device();
    let p = Protocol::default();
    let recs = [empty_recording(vec![disc([3.0, 0.5], 0.3)])];
    let cfg = TrainConfig::preset(Preset::Quick, ModelName::Hho).expect("learned");
    let fm = cfg.forecaster.init(&dev);
    let windows = vec![straight_window(3)];
    let pc = PredictConfig {
        samples: 4,
        best_of: 4,
        ..PredictConfig::default()
    };
    let a = predict(&fm, &cfg.forecaster, &recs, &windows, &p, &pc, &dev).expect("predict");
    let b = predict(&fm, &cfg.forecaster, &recs, &windows, &p, &pc, &dev).expect("predict");
    assert_eq!(a, b);
}

#[test]
fn nan_input_is_refused() {
    let p = Protocol::default();
    let recs = [empty_recording(vec![])];
    let mut w = straight_window(2);
    w.agents[1].xy[3] = [f64::NAN, 1.0];
    let err = GraphWindow::new(&w, &recs, &p, p.len(), 0.0).expect_err("NaN refused");
    assert!(
        matches!(
            err,
            ModelError::NonFinite {
                ped: 1,
                frame: 30,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("not finite"), "{err}");
}

#[test]
fn predictions_do_not_depend_on_the_thread_count() {
    let dev = backend::device();
    let p = Protocol::default();
    let recs = [empty_recording(vec![disc([3.0, 0.5], 0.3)])];
    let cfg = TrainConfig::preset(Preset::Quick, ModelName::Hho).expect("learned");
    let fm = cfg.forecaster.init(&dev);
    let windows: Vec<_> = (2..7).map(straight_window).collect();
    let run = |threads: usize| {
        let pc = PredictConfig {
            samples: 3,
            best_of: 2,
            batch_size: 1,
            threads,
            ..PredictConfig::default()
        };
        predict(&fm, &cfg.forecaster, &recs, &windows, &p, &pc, &dev).expect("predict")
    };
    let one = run(1);
    assert_eq!(one.windows.len(), windows.len());
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
}
