//! Any bytes into the LAS/LAZ reader: an error, never a panic; what reads
//! must write as LAS and read back with every point.
#![no_main]

use std::sync::Once;

use libfuzzer_sys::fuzz_target;
use travlab_core::io::decode_guard::in_guarded_decode;
use travlab_core::io::las::{LasOptions, read_las, write_las};

/// laz-rs's decoder panics on corrupt streams and `read_las` turns that
/// into an error; libfuzzer's hook aborts on any panic, so one raised in
/// the laz crate inside the guard is let through to it. Every other panic
/// (travlab's, the las crate's) still aborts.
fn let_guarded_laz_panics_through() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let abort = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let in_laz = info.location().is_some_and(|l| l.file().contains("/laz-"));
            if !(in_laz && in_guarded_decode()) {
                abort(info);
            }
        }));
    });
}

fuzz_target!(|data: &[u8]| {
    let_guarded_laz_panics_through();
    if let Ok((scene, _)) = read_las(data.to_vec()) {
        // Coordinates far apart can exceed what LAS stores at millimetres:
        // a clean refusal is fine, a written file must read back whole.
        if let Ok(out) = write_las(&scene, &LasOptions::default()) {
            let (again, _) = read_las(out).expect("a written scene reads");
            assert_eq!(again.len(), scene.len(), "round trip lost points");
        }
    }
});
