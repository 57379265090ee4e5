# Runs the project's CI script (.ci/run: format check, the test suite, `bench ci`) and keeps the
# CI report (reports/ci/) as an artefact.
name: ci

on:
  push:
  pull_request:

jobs:
  ci:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - name: Rust toolchain
        uses: dtolnay/rust-toolchain@master
        with:
          toolchain: "1.95"
          components: rustfmt, clippy
      - name: Cache cargo
        uses: Swatinem/rust-cache@v2
      - name: .ci/run
        run: .ci/run
      - name: Upload the CI report
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: ci-report
          path: reports/ci/
          if-no-files-found: warn
