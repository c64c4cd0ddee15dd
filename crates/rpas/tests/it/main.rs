//! The integration tests of `rpas`, one test binary (one link step
//! instead of one per file, as ripgrep's and rust-analyzer's `tests/it` do):
//! each module is a group of tests, run alone with `cargo test -p rpas --test it MODULE`.

mod cli_cluster;
mod cli_design;
mod cli_fly;
mod cli_fly_output;
mod cli_from_sweep;
mod cli_margins;
mod cli_missions;
mod cli_rcp;
mod cli_report;
mod common;
mod rough_edges;
mod sweep_cli;
