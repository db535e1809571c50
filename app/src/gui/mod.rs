//! The desktop (and web) app: a 3D point viewer and brush labelling of
//! support scenes.

mod actions;
pub mod app;
pub mod camera;
pub mod colors;
pub mod command;
pub mod document;
pub mod document_io;
mod files;
pub mod grow_brush;
pub mod grow_tool;
pub mod highlight;
mod highlighting;
pub mod history;
pub mod jobs;
mod labels;
pub mod legend;
mod message_log;
pub mod messages;
mod model_jobs;
pub mod panels;
pub mod platform;
pub mod predict;
mod recovery;
pub mod region;
mod renderer;
mod rerun_live;
pub mod scene_list;
pub mod select;
pub mod shortcuts;
pub mod tools;
pub mod train_job;
pub mod train_run;
mod training_runs;
pub mod viewport;
pub mod workspace;

pub use app::TravlabApp;

/// Depth bits the viewport asks of the window, so near points hide far ones.
pub const DEPTH_BITS: u8 = 24;

/// The eframe app: [`TravlabApp`] plus the GL context's lifetime.
pub struct EframeApp {
    pub app: TravlabApp,
}

impl EframeApp {
    pub fn new(cc: &eframe::CreationContext<'_>) -> EframeApp {
        EframeApp {
            app: TravlabApp::new(cc.gl.is_some()),
        }
    }
}

impl eframe::App for EframeApp {
    fn ui(&mut self, ui: &mut eframe::egui::Ui, _frame: &mut eframe::Frame) {
        self.app.ui(ui);
    }

    fn on_exit(&mut self, gl: Option<&eframe::glow::Context>) {
        // Unsaved labels survive closing the window.
        self.app.autosave_all();
        if let Some(gl) = gl {
            self.app.viewport.with_gpu(|g| g.destroy(gl));
        }
    }
}

/// Opens the app window, on `path` (a scene, a scene set) when given.
pub fn run_native(path: Option<std::path::PathBuf>) -> anyhow::Result<()> {
    platform::run_window(
        "travlab",
        DEPTH_BITS,
        Box::new(move |cc| {
            let mut app = EframeApp::new(cc);
            if let Some(path) = path {
                app.app.open_later(path);
            }
            Box::new(app)
        }),
    )
}
