//! The integration tests of `f16-dynamics`, one test binary (one link step
//! instead of one per file, as ripgrep's and rust-analyzer's `tests/it` do):
//! each module is a group of tests, run alone with `cargo test -p f16-dynamics --test it MODULE`.

mod golden;
mod lanes;
mod linearize;
mod nasa_check_cases;
mod trim;
