use clap::Parser;

fn main() -> std::process::ExitCode {
    zweibein::cli::run(zweibein::cli::Cli::parse())
}
