//! Any bytes as a SemanticKITTI scan and label file: an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use travlab_core::io::kitti::{read_labels, read_scan};

fuzz_target!(|data: &[u8]| {
    // The first byte splits the input into a scan and a label file.
    let Some((&split, rest)) = data.split_first() else { return };
    let at = (split as usize * rest.len() / 255).min(rest.len());
    let (scan, labels) = rest.split_at(at);
    if let Ok(scene) = read_scan(scan) {
        let _ = read_labels(labels, scene.len());
    }
});
