//! The desktop (and web) app: a 3D point viewer and brush labelling of
//! support scenes. Its rooms: `workspace` (the open documents, no egui),
//! `view` (what is drawn: the camera, colours, the brush's screen index),
//! `jobs` (work off the UI thread), `platform` (desktop or browser),
//! `panels` (each its own state, speaking in commands) and `shell` (the
//! app that applies them).

pub mod command;
pub mod jobs;
pub mod messages;
pub mod panels;
pub mod platform;
pub mod shell;
pub mod shortcuts;
pub mod view;
pub mod workspace;

pub use shell::TravlabApp;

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
            self.app.view.viewport.with_gpu(|g| g.destroy(gl));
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
