//! The one place a [`Command`] (a panel's) or an [`Action`] (a shortcut, a
//! menu button) is carried out.

use eframe::egui;

use crate::gui::command::Command;
use crate::gui::platform::{self, CAPS};
use crate::gui::shell::TravlabApp;
use crate::gui::shortcuts::Action;
use crate::gui::view::tools::{Paint, Tool};

impl TravlabApp {
    pub(crate) fn apply(&mut self, ctx: &egui::Context, command: Command) {
        match command {
            Command::Action(action) => self.act(ctx, action),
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
            Command::SetTools(tools) => self.tools = *tools,
            Command::SetAccept {
                threshold,
                overwrite,
            } => self.set_accept(threshold, overwrite),
            Command::SetGrowThreshold(c) => {
                self.grow.min_cosine = c;
                self.regrow();
            }
            Command::StartTraining { fine_tune } => self.start_training(fine_tune),
            Command::PauseTraining(paused) => self.pause_training(paused),
            Command::CancelTraining => self.cancel_training(),
            Command::ChooseTrainingSet => self.choose_training_set(),
            Command::OpenTraining => self.training.open = true,
            Command::ToggleMessageLog => self.message_log.open = !self.message_log.open,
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
                    platform::pick_model(&self.inbox, ctx);
                }
            }
            Command::SetPointSize(px) => self.viewport.point_size_px = px,
            Command::SendToRerun { url } => self.send_to_rerun(url.as_deref()),
            Command::StopRerun => {
                self.rerun = None;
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
            Action::Help => self.show_help = !self.show_help,
            Action::Navigate => self.tools.tool = Tool::Navigate,
            Action::Brush => self.tools.tool = Tool::Brush,
            Action::Lasso => self.tools.tool = Tool::Lasso,
            Action::Grow => self.tools.tool = Tool::Grow,
            Action::AcceptPredictions => self.preview_accept(),
            // One preview at a time: the accepted predictions', else the grow brush's.
            Action::ApplyPreview if self.accept.preview.is_some() => self.apply_accept(),
            Action::ApplyPreview => self.apply_grow(),
            Action::CancelPreview => {
                self.cancel_accept();
                self.cancel_grow();
            }
            Action::PaintPositive => self.tools.paint = Paint::Positive,
            Action::PaintNegative => self.tools.paint = Paint::Negative,
            Action::Erase => self.tools.paint = Paint::Erase,
            Action::BrushSmaller => self.tools.set_radius(self.tools.radius_px / 1.25),
            Action::BrushBigger => self.tools.set_radius(self.tools.radius_px * 1.25),
            Action::PointsSmaller => {
                self.viewport.point_size_px = (self.viewport.point_size_px - 1.0).max(1.0)
            }
            Action::PointsBigger => {
                self.viewport.point_size_px = (self.viewport.point_size_px + 1.0).min(20.0)
            }
            Action::ResetView => self.reframe = true,
            Action::TopView => self.viewport.camera = self.viewport.camera.top(),
            Action::SideView => self.viewport.camera = self.viewport.camera.side(),
            Action::VisibleOnly => self.tools.visible_only = !self.tools.visible_only,
            Action::Overwrite => self.tools.overwrite = !self.tools.overwrite,
            Action::HeightBand => self.tools.height_band = !self.tools.height_band,
            Action::Color(mode) => self.set_color_mode(mode),
            Action::RunModel => self.run_model(),
            Action::CancelModel => self.cancel_model(),
            Action::ShowTraining => self.toggle_training(),
            Action::ShowProxies => self.proxies.open = !self.proxies.open,
            Action::ShowLabelNext => self.label_next.open = !self.label_next.open,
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
