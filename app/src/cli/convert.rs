//! `travlab convert IN OUT [--las-negative-class N]`: any scene format to
//! any other, by the extensions.

use std::path::Path;

use anyhow::{Result, bail};
use travlab_core::io::{self, Format, WriteOptions};

pub fn run(input: &Path, output: &Path, las_negative_class: Option<u8>) -> Result<()> {
    if !io::is_scene_path(output) {
        bail!(
            "{}: unknown output format: use .ply, .pcd, .las, .laz or .bin",
            output.display()
        );
    }
    let file = travlab_core::sceneset::read_labelled(input)?;
    let mut options = WriteOptions {
        las_negative_class,
        asprs_class_ids: matches!(file.format, Format::Las(_)),
        ..WriteOptions::default()
    };
    if let Format::Pcd { dropped_nan, .. } = file.format
        && dropped_nan > 0
    {
        let note = format!(
            "{}: {dropped_nan} points with a NaN coordinate were dropped when read",
            input.display()
        );
        eprintln!("{note}");
        options.comments.push(note);
    }
    let written = io::write_scene_with(output, &file.scene, &options)?;
    for path in written {
        println!("wrote {} ({} points)", path.display(), file.scene.len());
    }
    Ok(())
}
