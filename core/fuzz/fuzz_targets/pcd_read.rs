//! Any bytes into the PCD reader: an error, never a panic; what reads must
//! write and read back the same.
#![no_main]

use libfuzzer_sys::fuzz_target;
use travlab_core::io::pcd::{read_pcd, write_pcd};

fuzz_target!(|data: &[u8]| {
    if let Ok((scene, _)) = read_pcd(data) {
        let mut out = Vec::new();
        write_pcd(&scene, &[], &[], &mut out).expect("a read scene writes");
        let (again, _) = read_pcd(&out).expect("a written scene reads");
        assert!(again == scene, "round trip changed the scene");
    }
});
