//! The `zweibein` binary: the command line ([`cli`]), which opens the viewer when no
//! subcommand is given.

use clap::Parser;

mod cli;

#[cfg(target_os = "linux")]
#[global_allocator]
static ALLOCATOR: cli::pages::HugePages = cli::pages::HugePages;

fn main() -> std::process::ExitCode {
    cli::run(cli::Cli::parse())
}
