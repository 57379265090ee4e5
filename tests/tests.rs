//! The integration tests: one binary, a module per stage.

mod model;
mod train;
mod util;
