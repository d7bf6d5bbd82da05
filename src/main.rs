//! The `edem-pipe` command line: parses, runs the verb (src/cli/), prints its error once and
//! sets the exit code (0 ok, 1 a stage failed, 2 bad input).

use std::process::ExitCode;

use clap::Parser;
use edem_pipe::cli::{self, Exit, args::Cli};

fn main() -> ExitCode {
    let args = match Cli::try_parse() {
        Ok(a) => a,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() {
                Exit::BadInput as u8
            } else {
                0
            });
        }
    };
    match cli::dispatch(args.command) {
        Ok(()) => ExitCode::from(Exit::Ok as u8),
        Err(e) => {
            if e.worth_printing() {
                cli::note(&format!("error: {e}"));
            }
            ExitCode::from(e.exit() as u8)
        }
    }
}
