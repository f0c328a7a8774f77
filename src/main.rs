//! `saac`: CLI dispatch and error handling only.

use std::process::ExitCode;

use clap::Parser;
use saac_console::app;
use saac_console::cli::Cli;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match app::dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // Not eprintln!: it panics when stderr is gone (a terminal closed by SIGHUP).
            use std::io::Write;
            let _ = writeln!(std::io::stderr(), "error: {}", e.message);
            ExitCode::from(e.status)
        }
    }
}
