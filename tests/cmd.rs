//! The CLI's messages, pinned as snapshot cases: one `tests/cmd/<case>.toml` per message (its
//! arguments, exit code and expected output; fixtures in `<case>.in/`), run by trycmd. A doubled
//! cause, a lost line number or a changed exit code fails here. `TRYCMD=overwrite cargo test
//! --release cmd` rewrites the expected output after a deliberate change.

#[test]
fn cli_messages() {
    trycmd::TestCases::new()
        .register_bin(
            "bench",
            std::path::PathBuf::from(env!("CARGO_BIN_EXE_bench")),
        )
        .env(
            "CROWDBENCH_DATASETS",
            crate::util::root().join("datasets").display().to_string(),
        )
        .case("tests/cmd/*.toml");
}
