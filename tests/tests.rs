//! The integration tests, one module per pipeline stage (ripgrep's layout).

mod cli;
mod data;
mod eval;
mod geometry;
mod scenario;
mod sim;
mod util;
