//! Any bytes into the LAS/LAZ reader: an error, never a panic; what reads
//! must write as LAS and read back with every point.
#![no_main]

use libfuzzer_sys::fuzz_target;
use travlab_core::io::las::{LasOptions, read_las, write_las};

fuzz_target!(|data: &[u8]| {
    if let Ok((scene, _)) = read_las(data.to_vec()) {
        // Coordinates far apart can exceed what LAS stores at millimetres:
        // a clean refusal is fine, a written file must read back whole.
        if let Ok(out) = write_las(&scene, &LasOptions::default()) {
            let (again, _) = read_las(out).expect("a written scene reads");
            assert_eq!(again.len(), scene.len(), "round trip lost points");
        }
    }
});
