//! The one file that names the burn backend.
//!
//! burn 0.22 carries the backend in a runtime [`Device`], so model code has no backend type
//! parameter; this module picks the device. CPU: `flex` (the default feature; burn's pure-Rust
//! CPU backend, faster than `ndarray` on this model's training step, see the README figures) or
//! `ndarray` (`--no-default-features --features ndarray`, deprecated upstream). GPU backends are
//! cargo features (`wgpu`, `cuda`) used with `--no-default-features`.

pub use burn::tensor::Device;

/// The backend's name, recorded in checkpoints and reports.
#[cfg(feature = "flex")]
pub const BACKEND: &str = "flex";
#[cfg(all(not(feature = "flex"), feature = "ndarray"))]
pub const BACKEND: &str = "ndarray";
#[cfg(all(not(feature = "flex"), not(feature = "ndarray")))]
pub const BACKEND: &str = "default";

/// The inference device (no autodiff).
pub fn device() -> Device {
    #[cfg(feature = "flex")]
    {
        Device::flex()
    }
    #[cfg(all(not(feature = "flex"), feature = "ndarray"))]
    {
        #[allow(deprecated)]
        Device::ndarray()
    }
    #[cfg(all(not(feature = "flex"), not(feature = "ndarray")))]
    {
        Device::default()
    }
}

/// The training device: [`device`] with autodiff.
pub fn train_device() -> Device {
    device().autodiff()
}
