//! The desktop: threads, files by path, rfd's dialogs, the native window.

use std::path::PathBuf;

use eframe::egui;
use travlab_core::io::SCENE_EXTENSIONS;

use super::types::{Caps, Inbox, Incoming};
use crate::gui::workspace::document::Document;
use crate::gui::workspace::document_io;

pub const CAPS: Caps = Caps {
    threads: true,
    file_paths: true,
    rerun: true,
};

/// Milliseconds from an arbitrary start, for timing a selection.
pub fn now_ms() -> f64 {
    use std::sync::OnceLock;
    static START: OnceLock<std::time::Instant> = OnceLock::new();
    START
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_secs_f64()
        * 1000.0
}

/// Runs `work` off the UI thread.
pub fn spawn(work: impl FnOnce() + Send + 'static) {
    std::thread::spawn(work);
}

/// The open dialog: scenes and scene sets, into `inbox`.
pub fn pick_scenes(inbox: &Inbox, ctx: &egui::Context) {
    let picked = rfd::FileDialog::new()
        .add_filter(
            "scenes and scene sets",
            &[SCENE_EXTENSIONS.as_slice(), &["toml"]].concat(),
        )
        .set_title("Open a scene or a scenes.toml")
        .pick_files();
    for path in picked.unwrap_or_default() {
        inbox.push(Incoming::Path(path));
    }
    ctx.request_repaint();
}

/// Files dropped on the window, into `inbox`.
pub fn take_dropped(inbox: &Inbox, ctx: &egui::Context) {
    for file in ctx.input(|i| i.raw.dropped_files.clone()) {
        inbox.push(Incoming::Path(file.path().to_path_buf()));
    }
}

/// Saves `doc`'s labels beside its scan; what to tell the user.
pub fn save_labels(doc: &mut Document) -> Result<Option<String>, String> {
    document_io::save(doc)
        .map(|path| Some(format!("saved {}", path.display())))
        .map_err(|e| format!("not saved (labels kept): {e}"))
}

/// Saves `doc`'s labels where the user picks (never over the scan).
pub fn save_labels_as(doc: &mut Document) -> Result<Option<String>, String> {
    let suggested = doc.support_path();
    let mut dialog = rfd::FileDialog::new()
        .add_filter("PLY", &["ply"])
        .set_title("Save labels as");
    if let Some(dir) = suggested.parent() {
        dialog = dialog.set_directory(dir);
    }
    if let Some(name) = suggested.file_name() {
        dialog = dialog.set_file_name(name.to_string_lossy());
    }
    let Some(path) = dialog.save_file() else {
        return Ok(None);
    };
    if path == doc.source {
        return Err("not saved: that is the source scan; labels go to a new file".into());
    }
    travlab_core::io::write_scene(&path, &doc.scene)
        .map(|_| Some(format!("saved {}", path.display())))
        .map_err(|e| format!("not saved (labels kept): {e}"))
}

/// Writes `doc`'s unsaved labels to its autosave file.
pub fn autosave(doc: &mut Document) -> Result<(), String> {
    document_io::autosave(doc)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// A folder the user picks.
pub fn pick_folder(title: &str) -> Option<PathBuf> {
    rfd::FileDialog::new().set_title(title).pick_folder()
}

/// A scene set's `scenes.toml` the user picks.
pub fn pick_scene_set() -> Option<PathBuf> {
    rfd::FileDialog::new()
        .set_title("Scene set (scenes.toml)")
        .add_filter("scenes.toml", &["toml"])
        .pick_file()
}

/// Builds the app once the window has its GL context.
pub type AppFactory = Box<dyn FnOnce(&eframe::CreationContext<'_>) -> Box<dyn eframe::App>>;

/// Opens the app's window and runs it until it closes.
pub fn run_window(title: &str, depth_bits: u8, make: AppFactory) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(title)
            .with_inner_size([1280.0, 800.0])
            .with_drag_and_drop(true),
        depth_buffer: depth_bits,
        ..Default::default()
    };
    eframe::run_native(title, options, Box::new(move |cc| Ok(make(cc))))
        .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}
