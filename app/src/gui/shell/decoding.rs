//! Files read into scenes off the page (`jobs::decode_queue`): the scene that comes
//! back is opened, or counted and learnt from, as its file was asked for.
//! A reader that dies on a file takes only its worker with it.

use crate::gui::jobs::decode_queue::{Read, Then};
use crate::gui::jobs::decode_work::DecodeWork;
use crate::gui::shell::TravlabApp;

impl TravlabApp {
    /// Reads `work`'s file in a worker; its scene is then opened as `then` says.
    pub(crate) fn decode_then(&mut self, work: DecodeWork, then: Then) {
        let ctx = self.host.ctx.clone().unwrap_or_default();
        self.jobs.decoding.push(work, then, &ctx);
    }

    /// Takes a scene read off the frame: opened, or counted and learnt
    /// from, as its file was asked for.
    pub(crate) fn take_read(&mut self, (path, then, scene): Read) {
        match then {
            Then::Open => match scene {
                Ok(scene) => {
                    self.add_opened(path, scene, None);
                }
                Err(e) => self.error(format!("{}: {e}", path.display())),
            },
            Then::Listed => self.take_listed_scene(&path, scene),
        }
    }
}
