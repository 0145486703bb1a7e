//! The `inbetween` binary: parse the arguments, run the command, exit with its status (the commands
//! are in `cli/`).

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
