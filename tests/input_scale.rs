//! Inputs scaled to unit spread (`normalise_inputs`): the spreads are measured on the training
//! part and recorded in `run.json`; a scaled model equals the unscaled one fed divided inputs;
//! a run loads with its scale; a run whose scale is missing is refused; the field is written
//! only when on (configs and cache keys of the runs before it are unchanged).

use burn::tensor::Tensor;
use crowdbench::data::{Protocol, windows_of};
use crowdbench::model::batch::{Batch, GraphWindow, batch_data};
use crowdbench::model::{InputScale, ModelName, backend};
use crowdbench::train::{Preset, TrainConfig, TrainOptions, open_run, train};

use crate::model_util::synthetic_recording;
use crate::train::{data, tiny_config};

fn values(t: Tensor<3>) -> Vec<f32> {
    t.try_into_vec_as::<f32>().expect("readable tensor")
}

#[test]
fn spreads_are_the_rms_of_the_inputs_fed() {
    let p = Protocol::default();
    let recs = vec![synthetic_recording("scale", 8, 40, 4)];
    let windows = windows_of(&recs, &p);
    let s = InputScale::measure(&windows, &recs, &p, true, 4.0).expect("finite");
    // The synthetic walkers move 0.45–0.57 m per step, mostly along x: the per-coordinate RMS
    // of the displacements is about speed / √2.
    assert!(s.disp_m > 0.3 && s.disp_m < 0.45, "{s:?}");
    assert!(s.node_m > s.disp_m && s.rel_m > s.node_m, "{s:?}");
    // Obstacle vectors lie within λ = 4 m.
    assert!(s.obst_m > 0.0 && s.obst_m < 4.0, "{s:?}");
    let without = InputScale::measure(&windows, &recs, &p, false, 4.0).expect("finite");
    assert_eq!(without.obst_m, 1.0);
    assert_eq!(without.disp_m, s.disp_m);
}

#[test]
fn a_scaled_model_is_the_unscaled_one_fed_divided_inputs() {
    let dev = backend::device();
    let p = Protocol::default();
    let recs = vec![synthetic_recording("gain", 6, 30, 3)];
    let windows = windows_of(&recs, &p);
    let gws: Vec<_> = windows[..2]
        .iter()
        .map(|w| GraphWindow::new(w, &recs, &p, p.len(), 0.7).expect("finite"))
        .collect();
    let cfg = TrainConfig::preset(Preset::Quick, ModelName::Hho).expect("learned");
    let scale = InputScale {
        disp_m: 0.25,
        node_m: 2.0,
        rel_m: 5.0,
        obst_m: 1.5,
    };
    let data = batch_data(&gws, true, 4.0, &p, p.len(), true);
    let mut divided = data.clone();
    for st in &mut divided.steps {
        for (v, s) in [
            (&mut st.disp, scale.disp_m),
            (&mut st.node, scale.node_m),
            (&mut st.rel, scale.rel_m),
            (&mut st.obst, scale.obst_m),
        ] {
            v.iter_mut().for_each(|x| *x = (f64::from(*x) / s) as f32);
        }
    }
    let scaled = cfg
        .forecaster
        .init(&dev)
        .with_input_scale(Some(&scale))
        .forward(&Batch::new(&data, &dev), p.pred, &dev);
    let plain = cfg.forecaster.init(&dev);
    let fed_divided = plain.forward(&Batch::new(&divided, &dev), p.pred, &dev);
    let fed_metres = plain.forward(&Batch::new(&data, &dev), p.pred, &dev);
    let (a, b, c) = (values(scaled), values(fed_divided), values(fed_metres));
    let gap = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max);
    assert!(gap < 1e-4, "scaled vs divided inputs: {gap}");
    let moved = a
        .iter()
        .zip(&c)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max);
    assert!(moved > 1e-2, "the scale changes the outputs: {moved}");
}

#[test]
fn a_normalising_run_records_its_training_spreads_and_loads_with_them() {
    let (tr, va) = data();
    let mut cfg = tiny_config(ModelName::Hho);
    cfg.forecaster.normalise_inputs = true;
    let dir = tempfile::tempdir().expect("tempdir");
    let run = dir.path().join("run");
    train(&cfg, &tr, &va, &run, &TrainOptions::default()).expect("trains");
    let p = Protocol::default();
    let expected = InputScale::measure(&windows_of(&tr, &p), &tr, &p, true, 4.0).expect("finite");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).expect("run.json"))
            .expect("json");
    assert_eq!(json["config"]["forecaster"]["normalise_inputs"], true);
    let (info, model) = open_run(&run, &backend::device()).expect("open");
    assert_eq!(
        info.input_scale,
        Some(expected),
        "measured on the training part"
    );
    assert_eq!(model.input_gain, Some(expected.gains()));

    // The same run with its spreads deleted is refused, naming run.json and the field.
    let mut bad = json.clone();
    bad.as_object_mut().expect("object").remove("input_scale");
    std::fs::write(run.join("run.json"), bad.to_string()).expect("write");
    let err = open_run(&run, &backend::device()).expect_err("no spreads");
    let msg = err.to_string();
    assert!(
        msg.contains("run.json") && msg.contains("input_scale"),
        "{msg}"
    );
}

#[test]
fn the_flag_and_the_spreads_are_written_only_when_on() {
    for preset in [Preset::Paper, Preset::Default, Preset::Quick] {
        let cfg = TrainConfig::preset(preset, ModelName::Hho).expect("learned");
        assert!(!cfg.forecaster.normalise_inputs);
        let v = serde_json::to_value(&cfg).expect("json");
        assert!(v["forecaster"].get("normalise_inputs").is_none(), "{v}");
    }
    let (tr, va) = data();
    let cfg = tiny_config(ModelName::Hh);
    let dir = tempfile::tempdir().expect("tempdir");
    let run = dir.path().join("run");
    train(&cfg, &tr, &va, &run, &TrainOptions::default()).expect("trains");
    let text = std::fs::read_to_string(run.join("run.json")).expect("run.json");
    assert!(
        !text.contains("input_scale") && !text.contains("normalise"),
        "{text}"
    );
    let (info, model) = open_run(&run, &backend::device()).expect("open");
    assert_eq!(info.input_scale, None);
    assert_eq!(model.input_gain, None);
}
