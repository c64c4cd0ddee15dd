//! The integration tests of `rcp-metrics`, one test binary (one link step
//! instead of one per file, as ripgrep's and rust-analyzer's `tests/it` do):
//! each module is a group of tests, run alone with `cargo test -p rcp-metrics --test it MODULE`.

mod properties;
mod quadrature;
