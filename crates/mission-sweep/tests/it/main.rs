//! The integration tests of `mission-sweep`, one test binary (one link step
//! instead of one per file, as ripgrep's and rust-analyzer's `tests/it` do):
//! each module is a group of tests, run alone with `cargo test -p mission-sweep --test it MODULE`.

mod common;
mod driver;
mod error_sources;
mod links;
mod manifest_pin;
mod rare;
mod rare_events;
mod rough_edges;
mod sim;
mod status;
