//! Weight averaging: an exponential moving average of the weights over the optimizer's steps
//! (`TrainConfig::weight_average`), which is what a run with it validates and keeps as `best`.
//!
//! Why: at batch 4 the validation ADE of a run moves by several centimetres from one epoch to
//! the next (hho_cv on zara1 at `long`: 0.483, 0.580, 0.461 m at epochs 3–5), so the epoch a
//! run happens to end on decides much of its score. The average of the last few hundred steps'
//! weights is a smoother model than any one of them (Polyak averaging; Izmailov et al. 2018 for
//! deep networks). The average lives on the inference device and carries the parameter ids of
//! the model it follows, so a checkpoint of it is byte-identical between equal runs.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::tensor::Tensor;

use crate::model::Forecaster;

struct Flatten(Vec<Tensor<1>>);

impl ModuleVisitor for Flatten {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let t = param.val();
        let n = t.shape().num_elements();
        self.0.push(t.reshape([n]));
    }
}

struct Blend {
    current: std::vec::IntoIter<Tensor<1>>,
    decay: f64,
}

impl ModuleMapper for Blend {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let Some(c) = self.current.next() else {
            return param;
        };
        let decay = self.decay;
        param.map(|avg| {
            let dims = avg.dims();
            avg.mul_scalar(decay) + c.reshape(dims).mul_scalar(1.0 - decay)
        })
    }
}

/// `decay · average + (1 − decay) · current`, parameter by parameter. `current` is the model
/// after a step, on the inference device (`model.valid()`), with the same structure as
/// `average`; both visit their parameters in the same order.
pub fn blend(average: Forecaster, current: &Forecaster, decay: f64) -> Forecaster {
    let mut f = Flatten(Vec::new());
    current.visit(&mut f);
    average.map(&mut Blend {
        current: f.0.into_iter(),
        decay,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelName;
    use crate::model::backend;
    use crate::train::{Preset, TrainConfig};

    fn values(m: &Forecaster) -> Vec<f32> {
        let mut f = Flatten(Vec::new());
        m.visit(&mut f);
        f.0.into_iter()
            .flat_map(|t| t.into_data().try_to_vec::<f32>().expect("f32"))
            .collect()
    }

    #[test]
    fn blend_mixes_every_parameter_and_keeps_the_ids() {
        let dev = backend::device();
        let mut cfg = TrainConfig::preset(Preset::Quick, ModelName::Hho).expect("learned");
        let a = cfg.forecaster.init(&dev);
        cfg.forecaster.seed += 1;
        let b = cfg.forecaster.init(&dev);
        let (va, vb) = (values(&a), values(&b));
        assert_eq!(va.len(), vb.len());
        assert!(va.iter().zip(&vb).any(|(x, y)| x != y));
        let m = blend(a.clone(), &b, 0.75);
        let vm = values(&m);
        for ((x, y), z) in va.iter().zip(&vb).zip(&vm) {
            assert!((0.75 * x + 0.25 * y - z).abs() < 1e-6, "{x} {y} {z}");
        }
        // Decay 1 keeps the average; the ids stay those of the average.
        assert_eq!(values(&blend(a.clone(), &b, 1.0)), va);
        struct Ids(Vec<String>);
        impl ModuleVisitor for Ids {
            fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
                self.0.push(p.id.to_string());
            }
        }
        let (mut ia, mut im) = (Ids(Vec::new()), Ids(Vec::new()));
        a.visit(&mut ia);
        m.visit(&mut im);
        assert_eq!(ia.0, im.0);
    }
}
