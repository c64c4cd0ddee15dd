//! The integration tests of `commlink`, one test binary (one link step
//! instead of one per file, as ripgrep's and rust-analyzer's `tests/it` do):
//! each module is a group of tests, run alone with `cargo test -p commlink --test it MODULE`.

mod properties;
mod reproducibility;
mod statistical;
