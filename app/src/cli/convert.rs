//! `travlab convert IN OUT`.

use std::path::Path;

use anyhow::{Result, bail};
use travlab_core::io;

pub fn run(input: &Path, output: &Path) -> Result<()> {
    if !io::is_scene_path(output) {
        bail!(
            "{}: unknown output format: use .ply or .bin",
            output.display()
        );
    }
    let file = travlab_core::sceneset::read_labelled(input)?;
    let written = io::write_scene(output, &file.scene)?;
    for path in written {
        println!("wrote {} ({} points)", path.display(), file.scene.len());
    }
    Ok(())
}
