//! "Where to label next": the regions of the open scene where the model is
//! least sure and where `t` and `s` disagree, ranked; a click frames one.
//! After a new prediction (a fine-tune) each listed region shows how its
//! margin changed.

use eframe::egui;
use travlab_core::label_next::{Options, Region, regions};
use travlab_core::sceneset::Role;

use crate::gui::command::{Command, Commands};
use crate::gui::shortcuts::Action;
use crate::gui::view::colors::ColorMode;
use crate::gui::workspace::DocId;
use crate::gui::workspace::document::Document;

use super::context::PanelCtx;

/// One suggested region, and its margin under a later prediction.
#[derive(Clone, Debug, PartialEq)]
pub struct RankedRegion {
    pub region: Region,
    /// Mean `|margin|` of its points under the newest prediction, once the
    /// list's own has been replaced.
    pub after: Option<f32>,
}

/// The lists of one document, from one of its predictions.
#[derive(Clone, Debug, PartialEq)]
pub struct Lists {
    pub doc: DocId,
    /// `Document::prediction_rev` of the prediction they were ranked on.
    pub prediction_rev: u64,
    pub unsure: Vec<RankedRegion>,
    pub disagree: Vec<RankedRegion>,
}

#[derive(Default)]
pub struct LabelNext {
    pub open: bool,
    pub lists: Option<Lists>,
}

/// Labelled points are left out (they are labelled already), unless the
/// labels are the scene's truth: an eval scene's, or a lone scan's made from
/// its class ids.
fn skips_labelled(doc: &Document) -> bool {
    match doc.role {
        Some(Role::Eval) => false,
        Some(Role::Query | Role::Support) => true,
        None => doc.scene.class_ids.is_none(),
    }
}

impl LabelNext {
    /// Ranks the regions of document `id` on its prediction.
    pub fn rank(&mut self, id: DocId, doc: &Document) {
        let Some(pred) = doc
            .prediction
            .as_ref()
            .filter(|p| p.len() == doc.scene.len())
        else {
            self.lists = None;
            return;
        };
        let labels = skips_labelled(doc).then_some(doc.scene.labels.as_slice());
        let (unsure, disagree) = regions(&doc.scene.positions_m, pred, labels, &Options::default());
        let entries = |v: Vec<Region>| {
            v.into_iter()
                .map(|region| RankedRegion {
                    region,
                    after: None,
                })
                .collect()
        };
        self.lists = Some(Lists {
            doc: id,
            prediction_rev: doc.prediction_rev,
            unsure: entries(unsure),
            disagree: entries(disagree),
        });
    }

    /// A new prediction of `doc`: listed regions learn their new margin.
    pub fn prediction_arrived(&mut self, id: DocId, doc: &Document) {
        let Some(pred) = &doc.prediction else { return };
        match &mut self.lists {
            Some(l) if l.doc == id && l.prediction_rev != doc.prediction_rev => {
                for e in l.unsure.iter_mut().chain(l.disagree.iter_mut()) {
                    e.after = e.region.mean_abs_margin_in(pred);
                }
            }
            _ => {}
        }
    }
}

impl LabelNext {
    /// The window, ranking the active scene's regions when they are not its.
    pub fn show(&mut self, ctx: &egui::Context, cx: &PanelCtx<'_>, out: &mut Commands) {
        if !self.open {
            return;
        }
        let mut open = true;
        let mut clicked = None;
        let mut rerank = false;
        let mut colour = false;
        let active = cx.workspace.active();
        let fresh = self.lists.as_ref().is_some_and(|l| Some(l.doc) == active);
        if !fresh && let Some(i) = active {
            self.rank(i, &cx.workspace[i]);
        }
        egui::Window::new("Where to label next (Ctrl+L)")
            .open(&mut open)
            .default_width(380.0)
            .default_pos([270.0, 380.0])
            .show(ctx, |ui| {
                let Some(lists) = &self.lists else {
                    ui.label(
                        "Run a model on the open scene (Ctrl+R) to see where it is least sure.",
                    );
                    return;
                };
                ui.horizontal(|ui| {
                    colour = ui.button("Colour by doubt (F11)").clicked();
                    rerank = ui
                        .button("New suggestions")
                        .on_hover_text("rank again on the newest prediction")
                        .clicked();
                });
                ui.label("Click a region to frame it; brush it, then fine-tune.");
                egui::ScrollArea::vertical()
                    .max_height(250.0)
                    .show(ui, |ui| {
                        for (title, entries, key) in [
                            (
                                "Least sure (smallest |S_pos - S_neg|)",
                                &lists.unsure,
                                "unsure",
                            ),
                            (
                                "t and s disagree (share of points)",
                                &lists.disagree,
                                "disagree",
                            ),
                        ] {
                            ui.strong(title);
                            if entries.is_empty() {
                                ui.label("none");
                                continue;
                            }
                            egui::Grid::new(key).striped(true).show(ui, |ui| {
                                for head in
                                    ["region", "points", "|margin|", "t, s disagree", "after"]
                                {
                                    ui.label(head);
                                }
                                ui.end_row();
                                for (rank, e) in entries.iter().enumerate() {
                                    let name = format!("{key} {}", rank + 1);
                                    if ui.button(&name).clicked() {
                                        clicked = Some((e.region.indices.clone(), name));
                                    }
                                    ui.label(e.region.indices.len().to_string());
                                    ui.label(format!("{:.3}", e.region.mean_abs_margin));
                                    ui.label(format!("{:.0} %", 100.0 * e.region.disagree_share));
                                    match e.after {
                                        Some(a) => {
                                            let d = a - e.region.mean_abs_margin;
                                            ui.label(format!("{a:.3} ({d:+.3})"))
                                        }
                                        None => ui.label("-"),
                                    };
                                    ui.end_row();
                                }
                            });
                        }
                    });
            });
        self.open = open;
        if colour {
            out.push(Command::Action(Action::Color(ColorMode::LabelNext)));
        }
        if rerank && let Some(i) = active {
            self.rank(i, &cx.workspace[i]);
        }
        if let Some((indices, what)) = clicked {
            out.push(Command::Highlight {
                indices,
                what,
                frame: true,
            });
        }
    }
}
