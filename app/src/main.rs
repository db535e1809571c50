use std::process::ExitCode;

use clap::Parser;

// Training and scene I/O allocate and free tensors of tens of megabytes;
// glibc returns each to the OS and faults it back in, mimalloc reuses it.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
