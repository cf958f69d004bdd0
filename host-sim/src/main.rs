//! `host-sim`: train and evaluate `lcs-nostd` classifier systems on the host.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    match cli::run(cli::args::Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("host-sim: error: {}", cli::escaped(&error.to_string()));
            if let Some(hint) = error.hint() {
                eprintln!("host-sim: hint: {hint}");
            }
            ExitCode::from(2)
        }
    }
}
