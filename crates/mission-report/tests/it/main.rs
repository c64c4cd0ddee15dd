//! The integration tests of `mission-report`, one test binary (one link step
//! instead of one per file, as ripgrep's and rust-analyzer's `tests/it` do):
//! each module is a group of tests, run alone with `cargo test -p mission-report --test it MODULE`.

mod error_sources;
mod plot_contours;
