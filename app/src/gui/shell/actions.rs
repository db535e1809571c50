//! The one place a [`Command`] (a panel's) or an [`Action`] (a shortcut, a
//! menu button) is carried out.

use eframe::egui;

use crate::gui::command::Command;
use crate::gui::panels::news::{PanelNews, Window};
use crate::gui::platform::{self, CAPS};
use crate::gui::shell::TravlabApp;
use crate::gui::shortcuts::Action;
use crate::gui::view::tools::{Paint, Tool};

impl TravlabApp {
    pub(crate) fn apply(&mut self, ctx: &egui::Context, command: Command) {
        match command {
            Command::Action(action) => self.act(ctx, action),
            Command::Job(news) => self.take_job_news(*news),
            Command::Paint(region) => {
                self.paint(&region);
            }
            Command::EndStroke => self.finish_stroke(),
            Command::Highlight {
                indices,
                what,
                frame,
            } => self.highlight(indices, what, frame),
            Command::ClearHighlight => self.clear_highlight(),
            Command::Activate(id) => self.activate(id, false),
            Command::Close(id) => self.close(id),
            Command::OpenListed { path, role } => self.open_scene(&path, Some(role)),
            Command::AddToSet => self.add_to_set(),
            Command::SetTools(tools) => self.view.tools = *tools,
            Command::SetAccept {
                threshold,
                overwrite,
            } => self.set_accept(threshold, overwrite),
            Command::SetGrowThreshold(c) => {
                self.view.grow.min_cosine = c;
                self.regrow();
            }
            Command::StartTraining { fine_tune } => self.start_training(fine_tune),
            Command::PauseTraining(paused) => self.pause_training(paused),
            Command::CancelTraining => self.cancel_training(),
            Command::ChooseTrainingSet => self.choose_training_set(),
            Command::OpenTraining => self.panels.hear(PanelNews::Show(Window::Training)),
            Command::ToggleMessageLog => self.panels.hear(PanelNews::Toggle(Window::MessageLog)),
            Command::DismissToast(i) => {
                let now = ctx.input(|i| i.time);
                if let Some(m) = self.messages.get_mut(i) {
                    m.dismiss(now);
                }
            }
            Command::ClearMessages => self.messages.clear(),
            Command::ChooseModelDir => {
                if CAPS.file_paths {
                    if let Some(dir) = platform::pick_folder("Model folder") {
                        self.set_model_dir(dir);
                    }
                } else {
                    platform::pick_model(&self.host.inbox, ctx);
                }
            }
            Command::SetPointSize(px) => self.view.viewport.point_size_px = px,
            Command::SendToRerun { url } => self.send_to_rerun(url.as_deref()),
            Command::StopRerun => {
                self.host.rerun = None;
                self.info("stopped sending to Rerun");
            }
            Command::Recover(p) => self.recover(p.doc, &p.recovery),
            Command::DiscardRecovery(p) => {
                if let Err(e) = platform::discard_autosave(&p.recovery) {
                    self.error(e);
                }
            }
            Command::DownloadModel(files) => {
                for (name, bytes) in [
                    ("model.json", &files.json),
                    ("model.safetensors", &files.weights),
                ] {
                    if let Err(e) = platform::download(name, bytes) {
                        self.error(format!("{name} not saved: {e}"));
                    }
                }
            }
            Command::Info(text) => self.info(text),
            Command::Error(text) => self.error(text),
        }
    }

    pub(crate) fn act(&mut self, ctx: &egui::Context, action: Action) {
        match action {
            Action::Open => self.open_dialog(ctx),
            Action::Save => self.save_active(),
            Action::SaveAs => self.save_as_dialog(),
            Action::Undo => self.undo(),
            Action::Redo => self.redo(),
            Action::Help => self.panels.hear(PanelNews::Toggle(Window::Help)),
            Action::Navigate => self.view.tools.tool = Tool::Navigate,
            Action::Brush => self.view.tools.tool = Tool::Brush,
            Action::Lasso => self.view.tools.tool = Tool::Lasso,
            Action::Grow => self.view.tools.tool = Tool::Grow,
            Action::AcceptPredictions => self.preview_accept(),
            // One preview at a time: the accepted predictions', else the grow brush's.
            Action::ApplyPreview if self.view.accept.preview.is_some() => self.apply_accept(),
            Action::ApplyPreview => self.apply_grow(),
            Action::CancelPreview => {
                self.cancel_accept();
                self.cancel_grow();
            }
            Action::PaintPositive => self.view.tools.paint = Paint::Positive,
            Action::PaintNegative => self.view.tools.paint = Paint::Negative,
            Action::Erase => self.view.tools.paint = Paint::Erase,
            Action::BrushSmaller => self.view.tools.set_radius(self.view.tools.radius_px / 1.25),
            Action::BrushBigger => self.view.tools.set_radius(self.view.tools.radius_px * 1.25),
            Action::PointsSmaller => {
                self.view.viewport.point_size_px = (self.view.viewport.point_size_px - 1.0).max(1.0)
            }
            Action::PointsBigger => {
                self.view.viewport.point_size_px =
                    (self.view.viewport.point_size_px + 1.0).min(20.0)
            }
            Action::ResetView => self.view.reframe = true,
            Action::TopView => self.view.viewport.camera = self.view.viewport.camera.top(),
            Action::SideView => self.view.viewport.camera = self.view.viewport.camera.side(),
            Action::VisibleOnly => self.view.tools.visible_only = !self.view.tools.visible_only,
            Action::Overwrite => self.view.tools.overwrite = !self.view.tools.overwrite,
            Action::HeightBand => self.view.tools.height_band = !self.view.tools.height_band,
            Action::Color(mode) => self.set_color_mode(mode),
            Action::RunModel => self.run_model(),
            Action::CancelModel => self.cancel_model(),
            Action::ShowTraining => self.panels.hear(PanelNews::Toggle(Window::Training)),
            Action::ShowProxies => self.panels.hear(PanelNews::Toggle(Window::Proxies)),
            Action::ShowLabelNext => self.panels.hear(PanelNews::Toggle(Window::LabelNext)),
            Action::OpenFolder => self.open_folder_dialog(),
            Action::NextScene | Action::PreviousScene
                if self.step_sequence(action == Action::NextScene) => {}
            Action::NextScene | Action::PreviousScene => {
                if let Some(a) = self.workspace.active()
                    && let Some(next) = self.workspace.step_from(a, action == Action::NextScene)
                {
                    self.activate(next, false);
                }
            }
        }
    }
}
