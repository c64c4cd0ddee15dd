//! The integration tests of `f16-control`, one test binary (one link step
//! instead of one per file, as ripgrep's and rust-analyzer's `tests/it` do):
//! each module is a group of tests, run alone with `cargo test -p f16-control --test it MODULE`.

mod gains;
mod golden;
mod lanes;
mod margins;
mod riccati;
