//! The proxy inspector: every proxy of the model's bank with its class, the
//! points of the open scene that took it, their mean margin, and its
//! closest proxy of the other class; sortable; a click highlights and
//! frames its points. Above the table, the bank's health.

use eframe::egui;
use travlab_core::bank::health::{BankHealth, NEAR_COSINE, bank_health};
use travlab_core::infer::Prediction;

use super::context::PanelCtx;
use crate::bank::{BankView, Occupancy};
use crate::gui::command::{Command, Commands};
use crate::gui::workspace::DocId;

/// One proxy as the table shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct ProxyRow {
    /// Its index in the bank (`0..K` positive).
    pub id: usize,
    pub positive: bool,
    /// Points of the scene whose most similar proxy it is.
    pub members: u64,
    /// Mean `S_pos - S_neg` of those points (NaN without members).
    pub mean_margin: f32,
    /// The largest cosine to a proxy of the other class.
    pub closest_cross: f32,
}

impl ProxyRow {
    pub fn empty(&self) -> bool {
        self.members == 0
    }

    /// Within [`NEAR_COSINE`] of a proxy of the other class.
    pub fn near_duplicate(&self) -> bool {
        self.closest_cross as f64 > NEAR_COSINE
    }
}

/// The rows of `bank` on one scene's prediction, and the bank's health there.
pub fn proxy_rows(bank: &BankView, pred: &Prediction) -> (Vec<ProxyRow>, BankHealth) {
    let (k, d) = (bank.per_class, bank.dim);
    let occupancy = Occupancy::of(pred, 2 * k);
    let mut margin_sum = vec![0.0f64; 2 * k];
    for (&p, &m) in pred.proxy.iter().zip(&pred.margin) {
        if let Some(s) = usize::try_from(p).ok().and_then(|p| margin_sum.get_mut(p))
            && m.is_finite()
        {
            *s += m as f64;
        }
    }
    let row = |i: usize| &bank.unit[i * d..(i + 1) * d];
    let cos = |a: usize, b: usize| row(a).iter().zip(row(b)).map(|(x, y)| x * y).sum::<f32>();
    let rows = (0..2 * k)
        .map(|id| {
            let positive = id < k;
            let others = if positive { k..2 * k } else { 0..k };
            let members = occupancy.counts[id];
            ProxyRow {
                id,
                positive,
                members,
                mean_margin: if members > 0 {
                    (margin_sum[id] / members as f64) as f32
                } else {
                    f32::NAN
                },
                closest_cross: others.map(|j| cos(id, j)).fold(f32::NEG_INFINITY, f32::max),
            }
        })
        .collect();
    let health = bank_health(&bank.unit, k, d, Some(&occupancy.counts));
    (rows, health)
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Column {
    #[default]
    Id,
    Class,
    Members,
    Margin,
    Closest,
}

/// The prediction a table was made from: a document at a revision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictionKey {
    pub doc: DocId,
    pub prediction_rev: u64,
}

/// The rows of one prediction, and the bank's health there.
#[derive(Clone, Debug)]
pub struct ProxyTable {
    pub key: PredictionKey,
    pub rows: Vec<ProxyRow>,
    pub health: BankHealth,
}

#[derive(Default)]
pub struct ProxyInspector {
    pub open: bool,
    pub sort: Column,
    pub descending: bool,
    /// The rows of the active document's latest prediction.
    pub table: Option<ProxyTable>,
    /// The proxy whose points are highlighted.
    pub selected: Option<usize>,
}

impl ProxyInspector {
    /// The rows in the table's order.
    pub fn sorted(&self) -> Vec<ProxyRow> {
        let Some(ProxyTable { rows, .. }) = &self.table else {
            return Vec::new();
        };
        let mut rows = rows.clone();
        let key = |r: &ProxyRow| -> f32 {
            match self.sort {
                Column::Id => r.id as f32,
                Column::Class => (!r.positive) as u8 as f32,
                Column::Members => r.members as f32,
                Column::Margin => r.mean_margin,
                Column::Closest => r.closest_cross,
            }
        };
        // NaN margins (empty proxies) go last either way.
        rows.sort_by(|a, b| {
            let (x, y) = (key(a), key(b));
            match (x.is_nan(), y.is_nan()) {
                (true, false) => std::cmp::Ordering::Greater,
                (false, true) => std::cmp::Ordering::Less,
                _ if self.descending => y.total_cmp(&x),
                _ => x.total_cmp(&y),
            }
            .then(a.id.cmp(&b.id))
        });
        rows
    }
}

impl ProxyInspector {
    /// Brings the rows up to the active scene's newest prediction.
    fn refresh(&mut self, cx: &PanelCtx<'_>) {
        let Some(id) = cx.workspace.active() else {
            self.table = None;
            return;
        };
        let doc = &cx.workspace[id];
        let key = PredictionKey {
            doc: id,
            prediction_rev: doc.prediction_rev,
        };
        if self.table.as_ref().is_some_and(|t| t.key == key) {
            return;
        }
        // A selection belongs to the table it was made in.
        self.selected = None;
        self.table = match (&cx.model.bank, &doc.prediction) {
            (Some(bank), Some(pred)) if pred.len() == doc.scene.len() => {
                let (rows, health) = proxy_rows(bank, pred);
                Some(ProxyTable { key, rows, health })
            }
            _ => None,
        };
    }

    /// Highlights and frames the points of the active scene that took
    /// proxy `id`.
    fn select(&mut self, id: usize, cx: &PanelCtx<'_>, out: &mut Commands) {
        let Some(pred) = cx
            .workspace
            .active_doc()
            .and_then(|d| d.prediction.as_ref())
        else {
            return;
        };
        let indices: Vec<u32> = (0..pred.proxy.len() as u32)
            .filter(|&i| pred.proxy[i as usize] == id as i32)
            .collect();
        self.selected = Some(id);
        out.push(Command::Highlight {
            indices,
            what: format!("proxy {id}"),
            frame: true,
        });
    }

    /// The window: the bank's health, a sortable table of its proxies.
    pub fn show(&mut self, ctx: &egui::Context, cx: &PanelCtx<'_>, out: &mut Commands) {
        if !self.open {
            return;
        }
        self.refresh(cx);
        let mut open = true;
        let mut clicked = None;
        let mut clear = false;
        let rows = self.sorted();
        let p = &mut *self;
        egui::Window::new("Proxies (Ctrl+P)")
            .open(&mut open)
            .default_width(420.0)
            .default_pos([270.0, 380.0])
            .show(ctx, |ui| {
                let Some(ProxyTable { health, .. }) = &p.table else {
                    ui.label("Run a model with a proxy bank on the open scene (Ctrl+R) to inspect its proxies.");
                    return;
                };
                let class = |name: &str, c: &travlab_core::bank::health::ClassHealth| {
                    format!(
                        "{name}: {} of {} occupied, {} distinct",
                        c.occupied.unwrap_or(0),
                        c.proxies,
                        c.distinct
                    )
                };
                ui.label(class("positive", &health.positive));
                ui.label(class("negative", &health.negative));
                let cross = format!(
                    "closest cross-class pair: cosine {:.3}; {} pairs above {NEAR_COSINE}",
                    health.closest_cross_cosine, health.cross_pairs_above_0_9
                );
                if health.cross_pairs_above_0_9 > 0 {
                    ui.colored_label(egui::Color32::LIGHT_RED, cross);
                } else {
                    ui.label(cross);
                }
                ui.horizontal(|ui| {
                    ui.label("Click a proxy to highlight its points.");
                    clear = ui.button("Clear highlight").clicked();
                });
                egui::ScrollArea::vertical().max_height(230.0).show(ui, |ui| {
                    egui::Grid::new("proxy table").striped(true).show(ui, |ui| {
                        for (column, head) in [
                            (Column::Id, "proxy"),
                            (Column::Class, "class"),
                            (Column::Members, "points"),
                            (Column::Margin, "mean margin"),
                            (Column::Closest, "closest other class"),
                        ] {
                            let arrow = match (p.sort == column, p.descending) {
                                (true, true) => " (desc)",
                                (true, false) => " (asc)",
                                _ => "",
                            };
                            if ui.button(format!("{head}{arrow}")).clicked() {
                                p.descending = p.sort == column && !p.descending;
                                p.sort = column;
                            }
                        }
                        ui.end_row();
                        for r in &rows {
                            let name = format!("proxy {}", r.id);
                            if ui.selectable_label(p.selected == Some(r.id), &name).clicked() {
                                clicked = Some(r.id);
                            }
                            ui.label(if r.positive { "positive" } else { "negative" });
                            if r.empty() {
                                ui.colored_label(egui::Color32::from_rgb(240, 190, 60), "0 (empty)");
                            } else {
                                ui.label(r.members.to_string());
                            }
                            ui.label(if r.mean_margin.is_nan() {
                                "-".to_string()
                            } else {
                                format!("{:+.3}", r.mean_margin)
                            });
                            let text = format!("{:.3}", r.closest_cross);
                            if r.near_duplicate() {
                                ui.colored_label(egui::Color32::LIGHT_RED, format!("{text} (near duplicate)"));
                            } else {
                                ui.label(text);
                            }
                            ui.end_row();
                        }
                    });
                });
            });
        self.open = open;
        // Closing the inspector drops the highlight it made.
        if clear || (!open && self.selected.is_some()) {
            self.selected = None;
            out.push(Command::ClearHighlight);
        }
        if let Some(id) = clicked {
            self.select(id, cx, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gui::workspace::Workspace;
    use crate::gui::workspace::document::Document;

    #[test]
    fn rows_count_members_and_mark_duplicates() {
        // Two proxies a class in 2-D: positive 0 and negative 2 on one spot.
        let bank = BankView {
            unit: vec![1.0, 0.0, 0.0, 1.0, 1.0, 0.0, -1.0, 0.0],
            per_class: 2,
            dim: 2,
        };
        let pred = Prediction {
            proxy: vec![0, 0, 2, 3, 3, 3],
            margin: vec![1.0, 3.0, -1.0, -2.0, -2.0, -5.0],
            ..Default::default()
        };
        let (rows, health) = proxy_rows(&bank, &pred);
        let members: Vec<u64> = rows.iter().map(|r| r.members).collect();
        assert_eq!(members, vec![2, 0, 1, 3]);
        assert_eq!(rows[0].mean_margin, 2.0);
        assert!(rows[1].empty() && rows[1].mean_margin.is_nan());
        assert!(rows[0].near_duplicate() && rows[2].near_duplicate());
        assert!(!rows[1].near_duplicate() && !rows[3].near_duplicate());
        assert_eq!(health.cross_pairs_above_0_9, 1);
        assert_eq!(health.positive.occupied, Some(1));
        let mut workspace = Workspace::default();
        let doc = workspace.add(Document::new(
            "a.ply".into(),
            travlab_core::Scene::from_positions(vec![[0.0; 3]; 6]),
            None,
        ));
        let inspector = ProxyInspector {
            sort: Column::Members,
            descending: true,
            table: Some(ProxyTable {
                key: PredictionKey {
                    doc,
                    prediction_rev: 1,
                },
                rows,
                health,
            }),
            ..Default::default()
        };
        let order: Vec<usize> = inspector.sorted().iter().map(|r| r.id).collect();
        assert_eq!(order, vec![3, 0, 2, 1]);
    }
}
