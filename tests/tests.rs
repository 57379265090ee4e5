//! The integration tests, one module per pipeline stage (ripgrep's layout).

mod anticipation;
mod calibrate;
mod checkpoint;
mod ci;
mod cli;
mod cmd;
mod contact;
mod cv_origin;
mod data;
mod eval;
mod fuzz;
mod geometry;
mod hardening;
mod limits;
mod model;
mod model_util;
mod run;
mod run_dir;
mod scenario;
mod sim;
mod stats;
mod stress;
mod train;
mod util;
mod visits;
