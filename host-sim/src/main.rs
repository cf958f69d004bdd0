//! `host-sim`: train and evaluate `lcs-nostd` classifier systems on the host.

mod cli;

use clap::{CommandFactory, FromArgMatches};
use std::process::ExitCode;

fn main() -> ExitCode {
    let matches = cli::args::with_defaults(cli::args::Cli::command()).get_matches();
    let parsed = cli::args::Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match cli::run(parsed) {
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
