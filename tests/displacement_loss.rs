//! The displacement error beside the NLL (`TrainConfig::displacement_loss`): the term is the
//! mean distance of the predicted means, it changes the steps, and it is recorded only when on.

use burn::tensor::{Tensor, TensorData};
use crowdbench::model::ModelName;
use crowdbench::model::backend;
use crowdbench::model::forecaster::displacement_error;
use crowdbench::train::{Preset, TrainConfig};

use crate::train::{an_option_changes_the_steps_and_resumes, data, tiny_config};

/// Two steps, three agents, the third masked out: the mean of the four distances of the first
/// two agents, whatever the σ and ρ outputs and the masked agent's error.
#[test]
fn displacement_error_is_the_mean_distance_of_the_unmasked_agents() {
    let dev = backend::device();
    #[rustfmt::skip]
    let out: Vec<f32> = vec![
        // step 1: μx, μy, log σx, log σy, ρ
        0.0, 0.0, 0.3, -0.2, 0.5,   1.0, 1.0, 0.0, 0.0, 0.0,   9.0, 9.0, 0.0, 0.0, 0.0,
        // step 2
        0.5, 0.5, -1.0, 1.0, -0.4,  0.0, 0.0, 0.0, 0.0, 0.0,   9.0, 9.0, 0.0, 0.0, 0.0,
    ];
    #[rustfmt::skip]
    let target: Vec<f32> = vec![
        3.0, 4.0,   1.0, 1.0,   0.0, 0.0,
        0.5, 1.5,   0.6, 0.8,   0.0, 0.0,
    ];
    let out = Tensor::<3>::from_data(TensorData::new(out, [2, 3, 5]), &dev);
    let target = Tensor::<3>::from_data(TensorData::new(target, [2, 3, 2]), &dev);
    let mask = Tensor::<1>::from_data(TensorData::new(vec![1.0f32, 1.0, 0.0], [3]), &dev);
    let got: f32 = displacement_error(out, target, mask).into_scalar();
    // Distances 5, 0 (√1e-6 = 0.001 with the guard), 1, 1.
    let want = (5.0 + 0.001 + 1.0 + 1.0) / 4.0;
    assert!((got - want).abs() < 1e-4, "{got} against {want}");
}

/// A run with the term trains other weights than the NLL alone, records its weight in
/// `run.json`, and resumes to the weights of an uninterrupted run; no preset writes the field.
#[test]
fn the_displacement_loss_changes_the_steps_resumes_and_is_recorded_only_when_on() {
    let (tr, va) = data();
    let mut cfg = tiny_config(ModelName::Hho);
    cfg.feed_predicted = 1.0;
    let run =
        an_option_changes_the_steps_and_resumes(&cfg, |c| c.displacement_loss = 2.0, &tr, &va);
    assert_eq!(run["config"]["displacement_loss"], 2.0, "{run}");
    for preset in [Preset::Quick, Preset::Default, Preset::Long, Preset::Paper] {
        let c = TrainConfig::preset(preset, ModelName::Hho).expect("learned");
        let v = serde_json::to_value(&c).expect("json");
        assert!(v.get("displacement_loss").is_none(), "{preset:?}: {v}");
        assert_eq!(serde_json::from_value::<TrainConfig>(v).expect("back"), c);
    }
}
