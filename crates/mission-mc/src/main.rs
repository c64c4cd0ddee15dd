//! The `rpas` command-line program.
fn main() {}
