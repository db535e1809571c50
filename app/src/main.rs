use std::process::ExitCode;

use clap::Parser;

// Training and scene I/O allocate and free tensors of tens of megabytes;
// glibc returns each to the OS and faults it back in, mimalloc reuses it.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// mimalloc's `mi_option_purge_delay` (its `mi_option_e`, v3): how long
/// freed memory stays committed before it goes back to the OS.
const MI_OPTION_PURGE_DELAY: libmimalloc_sys::mi_option_t = 15;

fn main() -> ExitCode {
    // Never purge: a training step frees and reallocates hundreds of
    // megabytes, and each purged page is faulted in and zeroed again by the
    // kernel (a third of the step's time at 45,056 points; `bench step`).
    // SAFETY: set once, before any other thread exists.
    #[allow(unsafe_code)]
    unsafe {
        libmimalloc_sys::mi_option_set(MI_OPTION_PURGE_DELAY, -1)
    };
    // candle captures a backtrace into every error where RUST_BACKTRACE is
    // set, and its message prints it: errors for users stay one line.
    // Panics keep their backtraces (RUST_BACKTRACE still applies to them).
    if std::env::var_os("RUST_LIB_BACKTRACE").is_none() {
        // SAFETY: set once, before any other thread exists.
        #[allow(unsafe_code)]
        unsafe {
            std::env::set_var("RUST_LIB_BACKTRACE", "0")
        };
    }
    // A decoder panic on a corrupt file comes back as that file's error
    // line: its default report would be a second, confusing message.
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !travlab_core::io::decode_guard::in_guarded_decode() {
            report(info);
        }
    }));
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
