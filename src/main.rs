//! The `bench` command line: parse, call into the library, print the error chain, exit.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = crowdbench::cli::Cli::parse();
    match crowdbench::cli::run(cli) {
        Ok(code) => code,
        Err(err) => {
            // A reader that closed the pipe (`bench eval | head`) wants no more output.
            let closed_pipe = err.chain().any(|c| {
                c.downcast_ref::<crowdbench::cli::StdoutError>()
                    .is_some_and(crowdbench::cli::StdoutError::is_closed_pipe)
            });
            if closed_pipe {
                return ExitCode::SUCCESS;
            }
            for line in crowdbench::cli::error_lines(&err) {
                eprintln!("{line}");
            }
            ExitCode::from(crowdbench::cli::exit_code(&err))
        }
    }
}
