//! Any bytes into the PLY reader (both decoders): an error, never a panic;
//! what reads must write and read back the same.
#![no_main]

use libfuzzer_sys::fuzz_target;
use travlab_core::io::ply::{read_ply, read_ply_generic, write_ply};

fuzz_target!(|data: &[u8]| {
    let fast = read_ply(data);
    let _ = read_ply_generic(data);
    if let Ok((scene, _)) = fast {
        let mut out = Vec::new();
        write_ply(&scene, &[], &mut out).expect("a read scene writes");
        let (again, _) = read_ply(&out).expect("a written scene reads");
        assert!(again == scene, "round trip changed the scene");
    }
});
