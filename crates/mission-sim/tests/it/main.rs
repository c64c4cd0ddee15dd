//! The integration tests of `mission-sim`, one test binary (one link step
//! instead of one per file, as ripgrep's and rust-analyzer's `tests/it` do):
//! each module is a group of tests, run alone with `cargo test -p mission-sim --test it MODULE`.

mod batch;
mod convergence;
mod golden_bits;
mod mission_files;
mod mission_write;
mod sampled_station;
mod splits;
mod validation;
