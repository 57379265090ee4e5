//! The integration tests, one module per pipeline stage (ripgrep's layout).

mod scenario;
mod sim;
