//! Records the git commit the binary is built from, for the reports' provenance
//! (`CROWDBENCH_GIT_COMMIT`: the commit, `-dirty` when tracked files differed from it when this
//! script last ran, or `unknown` outside a git checkout). The script reruns when HEAD or the
//! index changes (a commit, a checkout, a `git add`) and when the sources change: without the
//! latter, a binary built from edited sources after a clean build said the clean commit (the CI
//! gates of 2026-12-17 were first recorded as "at commit f2f57bf" from an edited tree).

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    // No optional locks: `git status` would otherwise refresh `.git/index`, which this script
    // watches, and cost one needless rerun.
    let o = Command::new("git")
        .env("GIT_OPTIONAL_LOCKS", "0")
        .args(args)
        .output()
        .ok()?;
    o.status
        .success()
        .then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).map(|c| {
        let dirty =
            git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
        if dirty { format!("{c}-dirty") } else { c }
    });
    println!(
        "cargo:rustc-env=CROWDBENCH_GIT_COMMIT={}",
        commit.unwrap_or_else(|| "unknown".into())
    );
    // `assets` holds the font the figures embed (`include_bytes!`).
    for f in [
        ".git/HEAD",
        ".git/index",
        "src",
        "assets",
        "Cargo.toml",
        "Cargo.lock",
    ] {
        if Path::new(f).exists() {
            println!("cargo:rerun-if-changed={f}");
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
