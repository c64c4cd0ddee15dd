//! The integration tests of `mission-analysis`, one test binary (one link step
//! instead of one per file, as ripgrep's and rust-analyzer's `tests/it` do):
//! each module is a group of tests, run alone with `cargo test -p mission-analysis --test it MODULE`.

mod envelope_cells;
mod envelope_stats;
mod surface_fit;
