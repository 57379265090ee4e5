//! The obstacle term of the loss (`TrainConfig::obstacle_loss`): its value is the mean depth in
//! the margin, its gradient pushes the predicted mean out along the obstacle's normal, a run with
//! it trains other weights and resumes to them, and it is recorded only when on.

use burn::tensor::{Tensor, TensorData};
use crowdbench::model::ModelName;
use crowdbench::model::backend;
use crowdbench::model::forecaster::obstacle_penetration;
use crowdbench::train::{Preset, TrainConfig};

use crate::model_util::disc;
use crate::train::{an_option_changes_the_steps_and_resumes, data, tiny_config};

/// The training data of `train::data` with thin posts between its lanes (every 2 m along each
/// lane, 0.5 m off it): the walkers' true positions weave about their lanes and pass them,
/// while predictions that miss the weave reach into their margin, so the term applies.
fn data_with_posts() -> (
    Vec<crowdbench::data::Recording>,
    Vec<crowdbench::data::Recording>,
) {
    let (mut tr, va) = data();
    let posts = (0..10)
        .flat_map(|lane| (-5..12).map(move |k| disc([2.0 * k as f64, lane as f64 + 0.5], 0.05)))
        .collect();
    tr[0].obstacles = posts;
    (tr, va)
}

/// One step, three agents: the first 0.1 m inside the margin along the normal (−1, 0), the
/// second clear (its offset too small), the third masked out. The value is the first's depth
/// over the two unmasked agents; the gradient of its mean x is −n / 2 = +0.5 (descent moves it
/// away from the obstacle), every other gradient 0.
#[test]
fn the_penetration_is_the_mean_depth_and_its_gradient_points_out() {
    let dev = backend::train_device();
    #[rustfmt::skip]
    let out: Vec<f32> = vec![
        // μx, μy, log σx, log σy, ρ
        0.9, 0.0, 0.3, -0.2, 0.5,   0.2, 0.0, 0.0, 0.0, 0.0,   0.9, 0.0, 0.0, 0.0, 0.0,
    ];
    let normal: Vec<f32> = vec![-1.0, 0.0, -1.0, 0.0, -1.0, 0.0];
    // c = r − n·(from − b) with from −1.5, b −0.5, r 0.2: −0.8 for the first and third; the
    // second's c − n·μ = −0.8 + 0.2 < 0.
    let offset: Vec<f32> = vec![-0.8, -0.8, -0.8];
    let out = Tensor::<3>::from_data(TensorData::new(out, [1, 3, 5]), &dev).require_grad();
    let normal = Tensor::<3>::from_data(TensorData::new(normal, [1, 3, 2]), &dev);
    let offset = Tensor::<3>::from_data(TensorData::new(offset, [1, 3, 1]), &dev);
    let mask = Tensor::<1>::from_data(TensorData::new(vec![1.0f32, 1.0, 0.0], [3]), &dev);
    let loss = obstacle_penetration(out.clone(), normal, offset, mask);
    let got: f32 = loss.clone().into_scalar();
    assert!((got - 0.05).abs() < 1e-6, "{got}");
    let grads = loss.backward();
    let g: Vec<f32> = out
        .grad(&grads)
        .expect("a gradient")
        .try_into_vec_as::<f32>()
        .expect("values");
    #[rustfmt::skip]
    let want = [
        0.5, 0.0, 0.0, 0.0, 0.0,   0.0, 0.0, 0.0, 0.0, 0.0,   0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    for (k, (a, b)) in g.iter().zip(want).enumerate() {
        assert!(
            (a - b).abs() < 1e-6,
            "gradient {k}: {a} against {b} ({g:?})"
        );
    }
}

/// A run with the term trains other weights than one without, records its weight in `run.json`,
/// and resumes to the weights of an uninterrupted run; only hho_cv's `default` and `long` write
/// the field.
#[test]
fn the_obstacle_loss_changes_the_steps_resumes_and_is_recorded_only_when_on() {
    let (tr, va) = data_with_posts();
    let mut cfg = tiny_config(ModelName::HhoCv);
    cfg.feed_predicted = 1.0;
    let run = an_option_changes_the_steps_and_resumes(&cfg, |c| c.obstacle_loss = 50.0, &tr, &va);
    assert_eq!(run["config"]["obstacle_loss"], 50.0, "{run}");
    // Only hho_cv at `default` and `long` (which inherits it) has the term.
    for preset in [Preset::Quick, Preset::Default, Preset::Long, Preset::Paper] {
        for model in [
            ModelName::Hh,
            ModelName::Hho,
            ModelName::HhCv,
            ModelName::HhoCv,
        ] {
            let c = TrainConfig::preset(preset, model).expect("learned");
            let v = serde_json::to_value(&c).expect("json");
            let on = model == ModelName::HhoCv && matches!(preset, Preset::Default | Preset::Long);
            match on {
                true => assert_eq!(v["obstacle_loss"], 160.0, "{preset:?} {model:?}: {v}"),
                false => assert!(
                    v.get("obstacle_loss").is_none(),
                    "{preset:?} {model:?}: {v}"
                ),
            }
            assert_eq!(serde_json::from_value::<TrainConfig>(v).expect("back"), c);
        }
    }
}
