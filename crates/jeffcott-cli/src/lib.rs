//! Library part of the `jeffcott` command line: figure output and (later)
//! the subcommands.

pub mod plot;
