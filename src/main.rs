//! The `zweibein` binary: the command line ([`cli`]), which opens the viewer when no
//! subcommand is given.

use clap::Parser;

mod cli;

fn main() -> std::process::ExitCode {
    zweibein::memory::keep_freed();
    cli::run(cli::Cli::parse())
}
