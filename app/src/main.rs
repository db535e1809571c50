use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = travlab_app::cli::Cli::parse();
    match travlab_app::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line, the whole chain of causes.
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}
