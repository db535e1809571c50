//! "Send to Rerun": the open scene with its labels and, once a model ran,
//! its predictions and proxy bank, to a viewer the app spawns (bound to
//! 127.0.0.1) or connects to. It keeps following the app: a stroke sends
//! the labels' class ids again (positions went once), a new prediction its
//! views, another scene its views and a blueprint for them.

use std::path::PathBuf;

use anyhow::Result;
use rerun::RecordingStream;
use rerun::blueprint::BlueprintActivation;

use crate::bank::{BankView, Occupancy};
use crate::gui::workspace::document::Document;
use crate::recording::{self, LabelsAre, Layout, SceneViews, SinkArgs, Timing};
use travlab_core::Role;

impl Drop for RerunLink {
    fn drop(&mut self) {
        // What is buffered reaches the viewer (or the file) before it goes;
        // on the UI thread, a viewer that went away may hold it 2 s at most.
        let _ = self
            .rec
            .flush_with_timeout(std::time::Duration::from_secs(2));
    }
}

/// What the viewer was last sent.
struct Sent {
    source: PathBuf,
    views: SceneViews,
    label_rev: u64,
    prediction_rev: u64,
}

/// A live recording of the app's open scene.
pub struct RerunLink {
    rec: RecordingStream,
    sent: Option<Sent>,
}

impl RerunLink {
    /// The URL of a viewer this app spawns.
    pub fn default_url() -> String {
        format!("rerun+http://127.0.0.1:{}/proxy", recording::SPAWN_PORT)
    }

    /// Spawns a viewer (`url` `None`) or connects to the one at `url`.
    pub fn open(url: Option<&str>, doc: &Document) -> Result<RerunLink> {
        let sinks = SinkArgs {
            rerun: url.is_none(),
            connect: url.map(str::to_string),
            rrd: None,
        };
        RerunLink::with_sinks(&sinks, doc)
    }

    /// A link to any sinks (the tests save a recording).
    pub fn with_sinks(sinks: &SinkArgs, doc: &Document) -> Result<RerunLink> {
        let bp = recording::blueprint(&[root_of(doc)], Layout::App, labels_are(doc));
        let opened = recording::open(sinks, "travlab app", bp);
        if let Some(e) = opened.failed.into_iter().next() {
            return Err(e);
        }
        let rec = opened
            .stream
            .ok_or_else(|| anyhow::anyhow!("rerun: no recording"))?;
        Ok(RerunLink { rec, sent: None })
    }

    /// Sends what changed in `doc` since the last call.
    pub fn sync(&mut self, doc: &Document, bank: Option<&BankView>) -> Result<()> {
        let are = labels_are(doc);
        if self.sent.as_ref().is_none_or(|s| s.source != doc.source) {
            if self.sent.is_some() {
                recording::blueprint(&[root_of(doc)], Layout::App, labels_are(doc)).send(
                    &self.rec,
                    BlueprintActivation {
                        make_active: true,
                        make_default: false,
                    },
                )?;
            }
            let views =
                SceneViews::new(&name_of(doc), doc.scene.positions_m.clone(), Timing::Static);
            views.log_contexts(&self.rec)?;
            self.sent = Some(Sent {
                source: doc.source.clone(),
                views,
                label_rev: u64::MAX,
                prediction_rev: 0,
            });
        }
        let sent = self.sent.as_mut().expect("set above");
        if sent.label_rev != doc.label_rev() {
            sent.views.log_labels(&self.rec, &doc.scene.labels, are)?;
            sent.label_rev = doc.label_rev();
        }
        if let Some(pred) = &doc.prediction
            && sent.prediction_rev != doc.prediction_rev
        {
            sent.views
                .log_prediction(&self.rec, pred, bank.map(|b| b.per_class))?;
            if let Some(b) = bank {
                let h = recording::log_bank(
                    &self.rec,
                    b,
                    &Occupancy::of(pred, b.proxies()),
                    Timing::Static,
                )?;
                recording::log_health(&self.rec, &h, None)?;
            }
            sent.prediction_rev = doc.prediction_rev;
        }
        Ok(())
    }
}

/// An eval scene's labels are its ground truth.
fn labels_are(doc: &Document) -> LabelsAre {
    if doc.role == Some(Role::Eval) {
        LabelsAre::Truth
    } else {
        LabelsAre::Labels
    }
}

fn name_of(doc: &Document) -> String {
    recording::scene_name(&doc.source)
}

fn root_of(doc: &Document) -> String {
    recording::scene_root(&name_of(doc))
}
