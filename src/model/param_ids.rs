//! Parameter ids derived from the seed and the module path.
//!
//! burn gives every new parameter a random [`ParamId`] and writes it into the `.bpk` file, so
//! two trainings with the same seed wrote the same tensors under different ids: the weights
//! agreed but the checkpoint bytes did not. [`seeded_ids`] replaces each id, after
//! initialisation, by the first 8 bytes of SHA-256(seed, path) (`head.weight`, `node.gates.bias`,
//! …): the same seed gives the same ids, so the same bytes, and the optimizer state (keyed by
//! id) follows. Loading a checkpoint keeps the ids it was saved with (burn restores them), so an
//! older checkpoint with random ids still loads and resumes against its own optimizer state.

use burn::module::{Flag, Module, ModuleMapper, Param, ParamId, ParameterValue};
use burn::tensor::{Bool, Int, Tensor};
use sha2::{Digest, Sha256};

/// The id of the parameter at `path` of a model initialised from `seed`.
pub fn param_id(seed: u64, path: &str) -> ParamId {
    let mut h = Sha256::new();
    h.update(b"crowdbench param id\0");
    h.update(seed.to_le_bytes());
    h.update(path.as_bytes());
    let d = h.finalize();
    let mut b = [0u8; 8];
    b.copy_from_slice(&d[..8]);
    ParamId::from(u64::from_le_bytes(b))
}

/// Walks a module, keeping the path of field names, and sets every parameter's id.
struct SeededIds {
    seed: u64,
    path: Vec<String>,
}

impl SeededIds {
    fn set<T: ParameterValue>(&self, mut param: Param<T>) -> Param<T> {
        param.id = param_id(self.seed, &self.path.join("."));
        param
    }
}

impl ModuleMapper for SeededIds {
    fn enter_module(&mut self, name: &str, _container_type: &str) {
        self.path.push(name.to_string());
    }

    fn exit_module(&mut self, _name: &str, _container_type: &str) {
        self.path.pop();
    }

    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        self.set(param)
    }

    fn map_int<const D: usize>(&mut self, param: Param<Tensor<D, Int>>) -> Param<Tensor<D, Int>> {
        self.set(param)
    }

    fn map_bool<const D: usize>(
        &mut self,
        param: Param<Tensor<D, Bool>>,
    ) -> Param<Tensor<D, Bool>> {
        self.set(param)
    }

    fn map_flag(&mut self, flag: Param<Flag>) -> Param<Flag> {
        self.set(flag)
    }
}

/// `module` with every parameter id derived from `seed` and the parameter's path.
pub fn seeded_ids<M: Module>(module: M, seed: u64) -> M {
    module.map(&mut SeededIds {
        seed,
        path: Vec::new(),
    })
}

/// The paths and ids of a module's parameters, in module order (for tests and diagnostics).
pub fn ids_of<M: Module>(module: &M) -> Vec<(String, ParamId)> {
    struct Collect {
        path: Vec<String>,
        out: Vec<(String, ParamId)>,
    }
    impl burn::module::ModuleVisitor for Collect {
        fn enter_module(&mut self, name: &str, _container_type: &str) {
            self.path.push(name.to_string());
        }
        fn exit_module(&mut self, _name: &str, _container_type: &str) {
            self.path.pop();
        }
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.out.push((self.path.join("."), param.id));
        }
    }
    let mut c = Collect {
        path: Vec::new(),
        out: Vec::new(),
    };
    module.visit(&mut c);
    c.out
}
