//! The desktop (and web) app: a 3D point viewer and brush labelling of
//! support scenes.

mod actions;
pub mod app;
pub mod camera;
pub mod colors;
pub mod document;
mod files;
pub mod grow_tool;
pub mod highlight;
pub mod history;
pub mod label_next;
mod labels;
pub mod legend;
mod menu_bar;
pub mod messages;
mod model_jobs;
#[cfg(not(target_arch = "wasm32"))]
mod predict;
#[cfg(not(target_arch = "wasm32"))]
pub mod proxy_inspector;
mod recovery;
pub mod region;
mod renderer;
#[cfg(not(target_arch = "wasm32"))]
pub mod rerun_link;
pub mod scene_list;
mod scenes_panel;
pub mod select;
pub mod shortcuts;
mod status_bar;
pub mod tools;
mod tools_panel;
#[cfg(not(target_arch = "wasm32"))]
pub mod train_job;
#[cfg(not(target_arch = "wasm32"))]
pub mod train_panel;
#[cfg(not(target_arch = "wasm32"))]
mod train_run;
pub mod viewport;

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
#[cfg(not(target_arch = "wasm32"))]
pub fn run_native(path: Option<std::path::PathBuf>) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_title("travlab")
            .with_inner_size([1280.0, 800.0])
            .with_drag_and_drop(true),
        depth_buffer: DEPTH_BITS,
        ..Default::default()
    };
    eframe::run_native(
        "travlab",
        options,
        Box::new(move |cc| {
            let mut app = EframeApp::new(cc);
            if let Some(path) = path {
                app.app.open_later(path);
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}
