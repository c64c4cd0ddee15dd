//! `rpas compare`: two complete sweeps row for row, every column bit for bit
//! (a cluster's merged shards against a single-process sweep, say).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use mission_sweep::compare_sweeps;
use serde_json::json;

use crate::output::outln;

/// Flags of `rpas compare`.
#[derive(Debug, Args)]
pub(crate) struct CompareArgs {
    /// A complete sweep directory (a whole or merged sweep).
    left: PathBuf,
    /// Another complete sweep directory.
    right: PathBuf,
    /// One JSON object on stdout instead of the text.
    #[arg(long)]
    json: bool,
}

/// The error of `rpas compare` when the sweeps hold different rows; the
/// program exits with code 3 for it (2 is bad input, 1 the file system).
#[derive(Debug)]
pub(crate) struct RowsDiffer;

impl std::fmt::Display for RowsDiffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the sweeps hold different rows")
    }
}

impl std::error::Error for RowsDiffer {}

/// `rpas compare`: prints what it found; [`RowsDiffer`] if the rows differ.
pub(crate) fn run(args: &CompareArgs) -> Result<()> {
    let c = compare_sweeps(&args.left, &args.right).with_context(|| {
        format!(
            "compare {} with {}",
            args.left.display(),
            args.right.display()
        )
    })?;
    let fingerprint = c
        .fingerprint_difference
        .as_ref()
        .map(|(field, l, r)| json!({ "field": field, "left": l, "right": r }));
    if args.json {
        let difference = c
            .first_difference
            .as_ref()
            .map(|d| json!({ "row": d.row, "field": d.field, "left": d.left, "right": d.right }));
        outln!(
            "{}",
            json!({
                "identical": c.identical(),
                "left_rows": c.left_rows,
                "right_rows": c.right_rows,
                "rows_compared": c.rows_compared,
                "first_difference": difference,
                "fingerprint_difference": fingerprint,
            })
        )?;
    } else {
        if c.identical() {
            outln!(
                "identical: {} rows, every column bit for bit",
                c.rows_compared
            )?;
        } else if let Some(d) = &c.first_difference {
            outln!(
                "differ: row {} {}: {} (left) vs {} (right); {} rows compared",
                d.row,
                d.field,
                d.left,
                d.right,
                c.rows_compared
            )?;
        } else {
            outln!(
                "differ: {} rows (left) vs {} (right); the first {} are identical",
                c.left_rows,
                c.right_rows,
                c.rows_compared
            )?;
        }
        match &c.fingerprint_difference {
            None => outln!("same sweep settings (fingerprint)")?,
            Some((field, l, r)) => {
                outln!("settings differ: {field} = {l} (left) vs {r} (right)")?;
            }
        }
    }
    if c.identical() {
        Ok(())
    } else {
        Err(RowsDiffer.into())
    }
}
