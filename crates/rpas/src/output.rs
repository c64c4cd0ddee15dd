//! Writing to stdout and stderr without panicking when the reader has gone
//! (`rpas missions | head -1`): `println!` panics on a closed pipe (Rust
//! ignores `SIGPIPE`), so the program writes through [`outln!`], [`out!`]
//! and [`errln!`] instead, which return the write's error; a closed pipe
//! becomes [`PipeClosed`], on which `main` exits quietly with status 0, as
//! `rg` does.

use std::io::{self, Write};

/// A write to stdout or stderr found its reader gone (a closed pipe).
/// `main` exits with status 0 and no message on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct PipeClosed;

impl std::fmt::Display for PipeClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the output's reader has gone (closed pipe)")
    }
}

impl std::error::Error for PipeClosed {}

/// The error of a write to a standard stream: [`PipeClosed`] for a closed
/// pipe, else the I/O error naming the stream.
pub(crate) fn stream_error(stream: &'static str, e: io::Error) -> anyhow::Error {
    if e.kind() == io::ErrorKind::BrokenPipe {
        anyhow::Error::new(PipeClosed)
    } else {
        anyhow::Error::new(e).context(format!("cannot write to {stream}"))
    }
}

/// Writes `args` to stdout.
pub(crate) fn stdout(args: std::fmt::Arguments<'_>) -> anyhow::Result<()> {
    io::stdout()
        .lock()
        .write_fmt(args)
        .map_err(|e| stream_error("stdout", e))
}

/// Writes `args` to stderr.
pub(crate) fn stderr(args: std::fmt::Arguments<'_>) -> anyhow::Result<()> {
    io::stderr()
        .lock()
        .write_fmt(args)
        .map_err(|e| stream_error("stderr", e))
}

/// Flushes stdout (at the end of the program: text written by [`out!`]
/// without a final newline may still be buffered).
pub(crate) fn flush_stdout() -> anyhow::Result<()> {
    io::stdout()
        .lock()
        .flush()
        .map_err(|e| stream_error("stdout", e))
}

/// Whether `e` is (or was caused by) [`PipeClosed`].
pub(crate) fn is_pipe_closed(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| cause.is::<PipeClosed>())
}

/// `println!` that returns the write's error (`outln!(...)?`).
macro_rules! outln {
    () => {
        $crate::output::stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::output::stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` that returns the write's error (`out!(...)?`).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::stdout(format_args!($($arg)*))
    };
}

/// `eprintln!` that returns the write's error (`errln!(...)?`).
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::output::stderr(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub(crate) use {errln, out, outln};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_broken_pipe_is_pipe_closed_and_other_errors_are_not() {
        let closed = stream_error("stdout", io::Error::from(io::ErrorKind::BrokenPipe));
        assert!(is_pipe_closed(&closed));
        let full = stream_error("stdout", io::Error::other("disk full"));
        assert!(!is_pipe_closed(&full));
        assert!(full.chain().any(|c| c.is::<io::Error>()));
        assert!(!is_pipe_closed(&anyhow::anyhow!("bad flag")));
    }
}
