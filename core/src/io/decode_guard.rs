//! A decoder of another crate that panics on corrupt data, turned into an
//! error. laz-rs's arithmetic decoder indexes its tables by what it reads
//! (found by fuzzing: a corrupt chunk table indexed past a symbol table),
//! and no check short of decoding finds that first.

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::FormatError;

thread_local! {
    static GUARDED: Cell<bool> = const { Cell::new(false) };
}

/// Whether this thread is inside [`guarded`]: a panic hook may stay quiet,
/// since the panic comes back as an error.
pub fn in_guarded_decode() -> bool {
    GUARDED.with(Cell::get)
}

/// Runs `decode`, a panic inside it becoming `what` with the panic's text.
/// Where panics abort (wasm32), a panic still aborts.
pub fn guarded<T>(
    what: &str,
    decode: impl FnOnce() -> Result<T, FormatError>,
) -> Result<T, FormatError> {
    let outer = GUARDED.with(|g| g.replace(true));
    let result = catch_unwind(AssertUnwindSafe(decode));
    GUARDED.with(|g| g.set(outer));
    result.unwrap_or_else(|payload| {
        let text = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Err(FormatError::new(format!("{what} ({text})")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_the_error_and_the_flag_is_restored() {
        assert!(!in_guarded_decode());
        let inside = guarded("corrupt", || Ok(in_guarded_decode())).unwrap();
        assert!(inside && !in_guarded_decode());
        let e = guarded::<()>("corrupt", || panic!("index 20 of 18")).unwrap_err();
        assert_eq!(e.to_string(), "corrupt (index 20 of 18)");
        assert!(!in_guarded_decode());
        assert!(guarded::<()>("x", || Err(FormatError::new("own"))).is_err());
    }
}
