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
    use gemm_common::cache::{CACHE_INFO, CacheInfo, PINNED_L1, kernel_params, pin_l1};

    fn cache(kib: usize, ways: usize) -> CacheInfo {
        CacheInfo {
            associativity: ways,
            cache_bytes: kib * 1024,
            cache_line_bytes: 64,
        }
    }

    fn fields(c: CacheInfo) -> (usize, usize, usize) {
        (c.cache_bytes, c.associativity, c.cache_line_bytes)
    }

    /// The patched gemm-common (`vendor/gemm-common/CROWDBENCH.md`; `PINNED_L1` and `pin_l1`
    /// exist only there, so without the patch this does not compile). A host's caches as
    /// another machine reports them (32 KiB 8-way L1d) come out with the pinned level 1 and
    /// their own levels 2 and 3, and the caches gemm uses here are pinned: on this workspace's
    /// machine, whose L1d is 48 KiB 12-way itself, only that first part tells the pin apart
    /// from the detected cache.
    #[test]
    fn gemm_sums_in_blocks_that_do_not_depend_on_the_host() {
        let pinned = (48 * 1024, 12, 64);
        assert_eq!(fields(PINNED_L1), pinned);
        let other_host = pin_l1([cache(32, 8), cache(256, 8), cache(2048, 16)]);
        assert_eq!(fields(other_host[0]), pinned);
        assert_eq!(fields(other_host[1]), (256 * 1024, 8, 64));
        assert_eq!(fields(other_host[2]), (2048 * 1024, 16, 64));
        assert_eq!(fields(CACHE_INFO[0]), pinned);
        // The f32 FMA kernel's mr and nr (16, 6), 128 columns: the summed dimension is split
        // into even blocks of at most 1024 (a 32 KiB 8-way L1d: 512, so 500 for 1500 terms).
        assert_eq!(kernel_params(64, 128, 2048, 16, 6, 4).kc, 1024);
        assert_eq!(kernel_params(64, 128, 1500, 16, 6, 4).kc, 750);
        assert_eq!(kernel_params(64, 128, 300, 16, 6, 4).kc, 300);
    }
}
