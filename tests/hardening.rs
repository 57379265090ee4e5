//! Hostile input, kills and closed pipes: each test is named after what broke before its fix.

use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::{bench, root, stderr};

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

fn tiny(dir: &Path) {
    copy_dir(&root().join("tests/cmd/bom.in"), dir);
}

#[test]
fn simulate_refuses_to_replace_a_real_dataset() {
    // Before: any directory holding a dataset.json was deleted and replaced (the real
    // datasets/eth_ucy included). Now only what `bench simulate` wrote is replaced.
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real");
    tiny(&real);
    let card = std::fs::read(real.join("dataset.json")).unwrap();
    let o = bench(
        dir.path(),
        &[
            "simulate",
            &root()
                .join("scenarios/stress/aware/aware_1_lamp_posts.json")
                .display()
                .to_string(),
            "--out",
            "real",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is not a directory `bench simulate` may replace"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(real.join("dataset.json")).unwrap(), card);
    // `--out .` is refused with a message, not "Device or resource busy".
    let o = bench(
        &real,
        &[
            "simulate",
            &root()
                .join("scenarios/stress/aware/aware_1_lamp_posts.json")
                .display()
                .to_string(),
            "--out",
            ".",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn a_kill_between_the_renames_of_a_replace_is_recovered() {
    // Before: a kill after `NAME` → `.NAME.old-PID` and before `.NAME.tmp-PID` → `NAME` left no
    // directory at NAME, and stray temporary directories were never cleaned.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let dead = 4_194_304u32; // above Linux's pid_max: never a live process
    std::fs::create_dir_all(d.join(format!(".ds.old-{dead}"))).unwrap();
    std::fs::write(d.join(format!(".ds.old-{dead}/marker")), "previous").unwrap();
    std::fs::create_dir_all(d.join(format!(".ds.tmp-{dead}"))).unwrap();
    crowdbench::fsutil::clean_leftovers(d, "ds");
    assert_eq!(
        std::fs::read_to_string(d.join("ds/marker")).unwrap(),
        "previous"
    );
    assert!(!d.join(format!(".ds.tmp-{dead}")).exists());
    // A replace that fails half-way keeps the previous version and leaves nothing behind.
    let r: Result<(), String> = crowdbench::fsutil::replace_dir(
        &d.join("ds"),
        |tmp| {
            std::fs::write(tmp.join("marker"), "new").unwrap();
            Err("disk full".into())
        },
        |p, e| format!("{}: {e}", p.display()),
    );
    assert!(r.is_err());
    assert_eq!(
        std::fs::read_to_string(d.join("ds/marker")).unwrap(),
        "previous"
    );
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 1);
}

#[test]
fn a_fifo_in_a_split_directory_does_not_block_eval() {
    // Before: `eval` opened every *.txt entry, and a FIFO blocked it forever.
    let dir = tempfile::tempdir().unwrap();
    tiny(dir.path());
    let fifo = dir.path().join("splits/s/test/zz.txt");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("mkfifo unavailable: skipped");
        return;
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_bench"))
        .args(["eval", "--dataset", ".", "--model", "cvm"])
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success());
            break;
        }
        if t0.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("bench eval blocked on a FIFO");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn upper_case_txt_files_are_read() {
    // Before: `.TXT` split files were silently ignored.
    let dir = tempfile::tempdir().unwrap();
    tiny(dir.path());
    std::fs::rename(
        dir.path().join("splits/s/test/rec.txt"),
        dir.path().join("splits/s/test/rec.TXT"),
    )
    .unwrap();
    let o = bench(dir.path(), &["eval", "--dataset", ".", "--model", "cvm"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_an_error() {
    // Before: `bench eval | head` and `> /dev/full` panicked with exit code 101.
    let mut child = Command::new(env!("CARGO_BIN_EXE_bench"))
        .args(["eval", "--model", "cvm", "--scene", "hotel"])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    if let Ok(full) = std::fs::File::create("/dev/full") {
        let o = Command::new(env!("CARGO_BIN_EXE_bench"))
            .args(["eval", "--model", "cvm", "--scene", "hotel"])
            .current_dir(root())
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("writing to standard output"),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn a_dataset_name_resolves_from_the_working_directory_only() {
    // Before: with no ./datasets/eth_ucy, `--dataset eth_ucy` silently used the source tree the
    // binary was built from, and the candidates were listed several times.
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_bench"))
        .args(["eval", "--dataset", "eth_ucy", "--model", "cvm"])
        .current_dir(dir.path())
        .env_remove("CROWDBENCH_DATASETS")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert_eq!(e.matches("datasets/eth_ucy/dataset.json").count(), 1, "{e}");
    assert!(!e.contains(env!("CARGO_MANIFEST_DIR")), "{e}");
    // An explicit root works from anywhere.
    let o = Command::new(env!("CARGO_BIN_EXE_bench"))
        .args([
            "eval",
            "--dataset",
            "eth_ucy",
            "--model",
            "cvm",
            "--scene",
            "hotel",
        ])
        .current_dir(dir.path())
        .env("CROWDBENCH_DATASETS", root().join("datasets"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
}

struct Poison(bool);

impl burn::module::ModuleMapper for Poison {
    fn map_float<const D: usize>(
        &mut self,
        param: burn::module::Param<burn::tensor::Tensor<D>>,
    ) -> burn::module::Param<burn::tensor::Tensor<D>> {
        if std::mem::replace(&mut self.0, false) {
            param.map(|t| t.mul_scalar(f32::NAN))
        } else {
            param
        }
    }
}

#[test]
fn a_checkpoint_with_nan_weights_is_refused() {
    // Before: NaN weights were scored with exit 0 (ADE `NaN`, `null` in the JSON).
    use burn::module::Module;
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let o = bench(
        &root(),
        &[
            "train",
            "--scene",
            "hotel",
            "--model",
            "hh",
            "--preset",
            "quick",
            "--epochs",
            "1",
            "--out",
            &run.display().to_string(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (info, model) =
        crowdbench::train::open_run(&run, &crowdbench::model::backend::device()).unwrap();
    let _ = info;
    // The loaded weights still read from the file: write the poisoned copy elsewhere first.
    let tmp = dir.path().join("poisoned.bpk");
    model.map(&mut Poison(true)).save_file(&tmp).unwrap();
    // As a trainer whose weights went NaN would have written them: digest.json agrees.
    let sha = crowdbench::data::ethucy::sha256_hex(&std::fs::read(&tmp).unwrap());
    for part in ["best", "last"] {
        let p = run.join(part).join("model.bpk");
        if p.is_file() {
            std::fs::copy(&tmp, &p).unwrap();
            let dp = run.join(part).join("digest.json");
            let mut d: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&dp).unwrap()).unwrap();
            d["model_sha256"] = sha.clone().into();
            std::fs::write(&dp, d.to_string()).unwrap();
        }
    }
    let o = bench(
        &root(),
        &["eval", "--checkpoint", &run.display().to_string()],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("not finite"), "{e}");
}
