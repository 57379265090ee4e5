//! The CPU a result was computed on, recorded beside it (`run.json`, `report.json`,
//! `table.json`).
//!
//! Why: the same commit, seed and config give bit-identical weights on one machine (tested),
//! but until the gemm patch below they did not on another. On 2026-12-24 every learned row of
//! the eight-model table differed from the committed references of 2026-12-17 to 2026-12-22 on
//! four of the five splits, by at most 0.0044 m of ADE, while the commit that had trained those
//! references, rebuilt that day, wrote the new bytes: the host under the workspace had changed
//! (README, "Measured (learned models)"). The cause was found the same day: the `gemm` crate
//! behind burn's flex backend sizes the blocks of a product's summed dimension from the host's
//! level-1 cache, so the weight gradients were summed in another order. That cache is now
//! pinned (`vendor/gemm-common/CROWDBENCH.md`); handed a 32 KiB 8-way cache, gemm reproduced
//! the hotel H-H and zara1 hho_cv rows of a table of 2026-12-18 to the last bit. What still
//! chooses its path by the CPU at run time is gemm's kernel (FMA, else scalar; its AVX-512
//! kernels are not built) and glibc's `expf` (by the same features), so the CPU stays part of
//! what a result depends on and is recorded.
//!
//! What is recorded: the model name, the SIMD features that such dispatch looks at, and the
//! cache sizes, as the operating system reports them (Linux: `/proc/cpuinfo` and
//! `/sys/devices/system/cpu/cpu0/cache`); a field the system does not report is left empty.

use serde::{Deserialize, Serialize};

/// The CPU of this machine.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cpu {
    /// `model name` of `/proc/cpuinfo` (empty where there is none).
    pub model: String,
    /// The SIMD features run-time dispatch looks at, of those this CPU has (x86-64: `sse4.1`,
    /// `avx`, `avx2`, `fma`, `avx512f`).
    pub features: Vec<String>,
    /// Cache sizes by level and kind (`L1d 48K`, `L2 1024K`, …), of the first core.
    pub caches: Vec<String>,
}

impl Cpu {
    /// `AMD EPYC (sse4.1, avx, avx2, fma, avx512f; caches L1d 48K, …)`, for the reports'
    /// Markdown.
    pub fn describe(&self) -> String {
        format!(
            "{} ({}; caches {})",
            if self.model.is_empty() {
                "unknown"
            } else {
                &self.model
            },
            self.features.join(", "),
            self.caches.join(", ")
        )
    }

    /// The CPU this process runs on (read once per process).
    pub fn this_machine() -> Cpu {
        static THIS: std::sync::OnceLock<Cpu> = std::sync::OnceLock::new();
        THIS.get_or_init(|| Cpu {
            model: model_name(&std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default()),
            features: features(),
            caches: caches(std::path::Path::new("/sys/devices/system/cpu/cpu0/cache")),
        })
        .clone()
    }
}

/// What a reused or resumed run's line adds when it was started on a CPU whose run-time dispatch
/// differs from `here`'s (other features, or another architecture): its weights may differ in
/// their last bits from a run trained here (the module doc). Nothing when the dispatch is the
/// same (another model or other caches: the cache gemm blocks by is pinned), or the run did not
/// record a CPU (runs before 2026-12-24). Not told apart: a run trained on another level-1
/// cache by a build between the CPU record and the pin (commits d23ec7b to 63a3d2c, the
/// afternoon of 2026-12-24), whose weights can differ.
pub fn other_cpu_note(recorded: Option<&Cpu>, here: &Cpu) -> Option<String> {
    let recorded = recorded?;
    (dispatch_features(recorded) != dispatch_features(here)).then(|| {
        format!(
            "; started on another CPU, {}, so a run trained here may differ in the last bits",
            recorded.describe()
        )
    })
}

/// The features that choose a path at run time: all that are recorded but `avx512f`, which
/// nothing in this build dispatches on (gemm's AVX-512 kernels sit behind its `x86-v4` feature,
/// not enabled).
fn dispatch_features(cpu: &Cpu) -> Vec<&str> {
    cpu.features
        .iter()
        .map(String::as_str)
        .filter(|f| *f != "avx512f")
        .collect()
}

/// The first `model name` of a `/proc/cpuinfo` text.
fn model_name(cpuinfo: &str) -> String {
    cpuinfo
        .lines()
        .find_map(|l| {
            let (key, value) = l.split_once(':')?;
            (key.trim() == "model name").then(|| value.trim().to_string())
        })
        .unwrap_or_default()
}

#[cfg(target_arch = "x86_64")]
fn features() -> Vec<String> {
    let mut out = Vec::new();
    for (name, has) in [
        ("sse4.1", std::arch::is_x86_feature_detected!("sse4.1")),
        ("avx", std::arch::is_x86_feature_detected!("avx")),
        ("avx2", std::arch::is_x86_feature_detected!("avx2")),
        ("fma", std::arch::is_x86_feature_detected!("fma")),
        ("avx512f", std::arch::is_x86_feature_detected!("avx512f")),
    ] {
        if has {
            out.push(name.to_string());
        }
    }
    out
}

#[cfg(target_arch = "aarch64")]
fn features() -> Vec<String> {
    if std::arch::is_aarch64_feature_detected!("neon") {
        vec!["neon".to_string()]
    } else {
        Vec::new()
    }
}

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
fn features() -> Vec<String> {
    Vec::new()
}

/// `L<level><d|i> <size>` of each `index*` directory under `dir` (Linux sysfs), sorted.
fn caches(dir: &std::path::Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let read = |p: std::path::PathBuf| {
        std::fs::read_to_string(p)
            .map(|s| s.trim().to_string())
            .unwrap_or_default()
    };
    let mut out: Vec<String> = entries
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with("index"))
        .filter_map(|e| {
            let p = e.path();
            let (level, kind, size) = (
                read(p.join("level")),
                read(p.join("type")),
                read(p.join("size")),
            );
            if level.is_empty() || size.is_empty() {
                return None;
            }
            let kind = match kind.as_str() {
                "Data" => "d",
                "Instruction" => "i",
                _ => "",
            };
            Some(format!("L{level}{kind} {size}"))
        })
        .collect();
    out.sort();
    out
}

#[cfg(test)]
mod tests {
    use super::{Cpu, caches, model_name, other_cpu_note};

    #[test]
    fn a_run_from_another_cpu_says_so() {
        let here = Cpu {
            model: "AMD EPYC".into(),
            features: vec!["avx2".into(), "fma".into(), "avx512f".into()],
            caches: vec!["L2 1024K".into()],
        };
        assert_eq!(other_cpu_note(Some(&here), &here), None);
        assert_eq!(other_cpu_note(None, &here), None);
        // Another model, other caches, no AVX-512: the same dispatch, so the same weights.
        let same_dispatch = Cpu {
            model: "Intel Xeon".into(),
            features: vec!["avx2".into(), "fma".into()],
            caches: vec!["L1d 32K".into(), "L2 256K".into()],
        };
        assert_eq!(other_cpu_note(Some(&same_dispatch), &here), None);
        // No FMA: gemm's scalar kernel and glibc's other expf.
        let mut there = here.clone();
        there.features.remove(1);
        let note = other_cpu_note(Some(&there), &here).unwrap();
        assert!(
            note.contains("another CPU, AMD EPYC (avx2, avx512f; caches L2 1024K)"),
            "{note}"
        );
    }

    #[test]
    fn the_model_name_is_the_first_of_cpuinfo() {
        let text = "processor\t: 0\nvendor_id\t: AuthenticAMD\nmodel name\t: AMD EPYC 9R14\n\
                    processor\t: 1\nmodel name\t: AMD EPYC 9R14\n";
        assert_eq!(model_name(text), "AMD EPYC 9R14");
        assert_eq!(model_name("no such key: 1\n"), "");
    }

    #[test]
    fn caches_are_read_by_level_and_kind() {
        let dir = std::env::temp_dir().join(format!("crowdbench_caches_{}", std::process::id()));
        for (i, level, kind, size) in [
            (0, "1", "Data", "48K"),
            (1, "1", "Instruction", "32K"),
            (2, "2", "Unified", "1024K"),
        ] {
            let d = dir.join(format!("index{i}"));
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join("level"), format!("{level}\n")).unwrap();
            std::fs::write(d.join("type"), format!("{kind}\n")).unwrap();
            std::fs::write(d.join("size"), format!("{size}\n")).unwrap();
        }
        std::fs::create_dir_all(dir.join("uevent_not_a_cache")).unwrap();
        assert_eq!(caches(&dir), ["L1d 48K", "L1i 32K", "L2 1024K"]);
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(caches(&dir).is_empty());
    }
}
