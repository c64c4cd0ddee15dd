//! `rpas merge`: combine the shards of a sweep into one sweep directory.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use mission_sweep::merge_shards;

use crate::output::errln;

/// Flags of `rpas merge`.
#[derive(Debug, Args)]
pub(crate) struct MergeArgs {
    /// Shard directories (each written by `rpas sweep --shard K/M`).
    #[arg(required = true)]
    shards: Vec<PathBuf>,

    /// Output directory of the merged sweep.
    #[arg(long)]
    out: PathBuf,
}

/// `rpas merge`.
pub(crate) fn run(args: &MergeArgs) -> Result<()> {
    let m = merge_shards(&args.shards, &args.out)
        .with_context(|| format!("merge into {}", args.out.display()))?;
    errln!(
        "merged {} shards of sweep {} ({} samples, {} chunks) into {}",
        args.shards.len(),
        m.sweep_id,
        m.fingerprint.samples,
        m.chunks_done,
        args.out.display()
    )?;
    Ok(())
}
