//! Reading a scene file's bytes into a scene, in a worker: a reader that
//! fails on a user's file in a way nobody foresaw (a panic, which aborts a
//! wasm32 module) takes its worker down, not the page with its scenes and
//! labels, and the page says which file it was.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use travlab_core::Scene;
use travlab_core::classmap::ClassMap;
use travlab_core::io::FormatError;
use travlab_core::sceneset::Role;

use super::reporter::Reporter;
use super::wire_scene::WireScene;
use super::work::{Step, Stepper, Work};

/// A file to read: its path (a name, for bytes that came without one), its
/// bytes, a SemanticKITTI scan's `.label`, and the map and role that turn
/// its class ids into labels.
#[derive(Serialize, Deserialize)]
pub struct DecodeWork {
    pub path: PathBuf,
    #[serde(with = "serde_bytes")]
    pub bytes: Vec<u8>,
    pub kitti_labels: Option<serde_bytes::ByteBuf>,
    pub class_map: Option<ClassMap>,
    pub role: Option<Role>,
}

/// The scene, or the file's one error line.
pub type DecodeEvent = Result<WireScene, String>;

impl Work for DecodeWork {
    type Event = DecodeEvent;
    const KIND: &'static str = "decode";
    const THREADED: bool = false;

    fn begin(self, _r: &Reporter<DecodeEvent>) -> Stepper<DecodeEvent> {
        let mut work = Some(self);
        Box::new(move |r| {
            if let Some(w) = work.take() {
                let labels = w.kitti_labels.as_deref().map(|b| &b[..]);
                let scene = decode(&w.path, w.bytes, labels, w.class_map, w.role);
                r.send(
                    scene
                        .map(|s| WireScene::from(&s))
                        .map_err(|e| e.to_string()),
                );
            }
            Step::Done
        })
    }
}

/// A scene from a file's bytes, labelled from its class ids by `class_map`
/// for its role (a lone scan's by its format's map, as an eval scene).
pub fn decode(
    path: &Path,
    bytes: Vec<u8>,
    kitti_labels: Option<&[u8]>,
    class_map: Option<ClassMap>,
    role: Option<Role>,
) -> Result<Scene, FormatError> {
    use travlab_core::io::kitti;
    let mut f = travlab_core::io::scene_from_bytes(path, bytes)?;
    if let Some(labels) = kitti_labels {
        // A scan's ids are SemanticKITTI's unless the map says what they are.
        f.scene.class_ids = Some(match class_map {
            Some(_) => kitti::read_label_ids(labels, f.scene.len())?,
            None => kitti::read_labels(labels, f.scene.len())?,
        });
    }
    if !f.labels_from_file {
        let map = class_map.unwrap_or_else(|| f.default_class_map());
        map.label_scene(&mut f.scene, role.unwrap_or(Role::Eval));
    }
    if f.scene.is_empty() {
        return Err(FormatError::new("the scene has no points"));
    }
    Ok(f.scene)
}
