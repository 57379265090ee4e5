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

#[cfg(test)]
mod tests {
    use gemm_common::cache::{CACHE_INFO, PINNED_L1, kernel_params};

    /// The patched gemm-common (`vendor/gemm-common/CROWDBENCH.md`; `PINNED_L1` exists only
    /// there, so without the patch this does not compile): the level-1 cache is the pinned one
    /// whatever this host has, so a product over 2048 terms is summed in two blocks of 1024 (a
    /// 32 KiB 8-way cache, as read on many hosts, gives four of 512).
    #[test]
    fn gemm_sums_in_blocks_that_do_not_depend_on_the_host() {
        let l1 = CACHE_INFO[0];
        let pinned = (48 * 1024, 12, 64);
        assert_eq!(
            (l1.cache_bytes, l1.associativity, l1.cache_line_bytes),
            pinned
        );
        let p = PINNED_L1;
        assert_eq!((p.cache_bytes, p.associativity, p.cache_line_bytes), pinned);
        // The f32 FMA kernel's mr and nr (16, 6), rows 64, columns 128.
        assert_eq!(kernel_params(64, 128, 2048, 16, 6, 4).kc, 1024);
        assert_eq!(kernel_params(64, 128, 300, 16, 6, 4).kc, 300);
    }
}
