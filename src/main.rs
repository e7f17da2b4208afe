//! The `cosim` binary: parses the command line and maps errors to exit codes
//! (2 bad input, 1 any other failure).

use std::process::ExitCode;

use clap::Parser;
use cosim::cli::{dispatch, exit_code, Cli};

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_code(&e))
        }
    }
}
