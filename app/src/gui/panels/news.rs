//! What the shell tells the panels. A panel's fields are its own: the
//! shell says what happened and [`Panels::hear`] lets each panel decide
//! what that changes, so no panel's state is written from outside it.

use eframe::egui;
use travlab_core::sceneset::Role;
use travlab_core::{Scene, SceneSet};

use super::Panels;
use crate::gui::workspace::DocId;
use crate::gui::workspace::document::Document;
use crate::gui::workspace::document_io::PendingRecovery;

/// A panel shown in a window of its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Window {
    Training,
    Proxies,
    LabelNext,
    MessageLog,
    /// The keyboard shortcuts.
    Help,
}

pub enum PanelNews<'a> {
    /// A window's button or shortcut: shown if hidden, hidden if shown.
    Toggle(Window),
    Show(Window),
    /// The scene set training would use now.
    TrainingSet(SceneSet),
    /// A run started: the next one writes a folder of its own.
    TrainingStarted,
    /// A browser's scene set, with its `train.toml` text if it has one.
    PageSet {
        set: SceneSet,
        train_toml: Option<&'a str>,
    },
    /// The bundled sample's query scenes in a browser, with its `train.toml`.
    SampleQuery {
        query: Vec<(String, Scene)>,
        train_toml: &'a str,
    },
    /// A set's query or support scene read in a browser: it trains in the page.
    PageScene {
        role: Role,
        name: String,
        scene: Scene,
    },
    /// A scene just opened has an autosave newer than its saved labels:
    /// it takes the offer.
    RecoveryOffered(PendingRecovery),
    /// The page's storage found one later: offered unless one is.
    RecoveryFound(PendingRecovery),
    /// A new prediction of a document.
    PredictionArrived {
        id: DocId,
        doc: &'a Document,
    },
    /// The messages shown as toasts this frame, and the viewport's corner.
    Toasts {
        shown: Vec<usize>,
        corner: egui::Pos2,
    },
}

impl Panels {
    pub fn hear(&mut self, news: PanelNews<'_>) {
        match news {
            PanelNews::Toggle(w) => {
                let open = self.window_open(w);
                *open = !*open;
            }
            PanelNews::Show(w) => *self.window_open(w) = true,
            PanelNews::TrainingSet(set) => self.training.take_set(set),
            PanelNews::TrainingStarted => self.training.fresh_out(),
            PanelNews::PageSet { set, train_toml } => self.training.take_page_set(set, train_toml),
            PanelNews::SampleQuery { query, train_toml } => {
                self.training.take_page_scenes(query, train_toml)
            }
            PanelNews::PageScene { role, name, scene } => {
                self.training.take_page_scene(role, name, scene)
            }
            PanelNews::RecoveryOffered(p) => self.recovery.pending = Some(p),
            PanelNews::RecoveryFound(p) => {
                self.recovery.pending.get_or_insert(p);
            }
            PanelNews::PredictionArrived { id, doc } => self.label_next.prediction_arrived(id, doc),
            PanelNews::Toasts { shown, corner } => {
                self.toasts.shown = shown;
                self.toasts.corner = corner;
            }
        }
    }

    fn window_open(&mut self, w: Window) -> &mut bool {
        match w {
            Window::Training => &mut self.training.open,
            Window::Proxies => &mut self.proxies.open,
            Window::LabelNext => &mut self.label_next.open,
            Window::MessageLog => &mut self.message_log.open,
            Window::Help => &mut self.show_help,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gui::workspace::document_io::Recovery;

    fn offer(path: &str) -> PendingRecovery {
        let mut w = crate::gui::workspace::Workspace::default();
        let doc = w.add(Document::new("s.ply".into(), Scene::default(), None));
        PendingRecovery {
            doc,
            recovery: Recovery {
                path: path.into(),
                modified_s: 0.0,
            },
        }
    }

    #[test]
    fn a_toggle_flips_its_window_only() {
        let mut p = Panels::default();
        p.hear(PanelNews::Toggle(Window::Proxies));
        assert!(p.proxies.open && !p.training.open && !p.label_next.open);
        p.hear(PanelNews::Toggle(Window::Proxies));
        p.hear(PanelNews::Show(Window::Training));
        p.hear(PanelNews::Show(Window::Training));
        assert!(!p.proxies.open && p.training.open);
    }

    #[test]
    fn an_opened_scenes_autosave_takes_the_offer_a_later_find_does_not() {
        let mut p = Panels::default();
        p.hear(PanelNews::RecoveryFound(offer("a")));
        p.hear(PanelNews::RecoveryFound(offer("b")));
        let on_offer = |p: &Panels| p.recovery.pending.as_ref().unwrap().recovery.path.clone();
        assert_eq!(on_offer(&p), std::path::PathBuf::from("a"));
        p.hear(PanelNews::RecoveryOffered(offer("c")));
        assert_eq!(on_offer(&p), std::path::PathBuf::from("c"));
    }

    #[test]
    fn a_page_scene_trains_once_and_only_for_query_or_support() {
        let mut p = Panels::default();
        for role in [Role::Query, Role::Query, Role::Support, Role::Eval] {
            p.hear(PanelNews::PageScene {
                role,
                name: "s.ply".into(),
                scene: Scene::default(),
            });
        }
        assert_eq!(p.training.page_query.len(), 1);
        assert_eq!(p.training.page_support.len(), 1);
        assert!(!p.training.wants_page_scene(Role::Query, "s.ply"));
        assert!(p.training.wants_page_scene(Role::Query, "t.ply"));
    }
}
