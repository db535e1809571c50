//! The desktop: threads, files by path, rfd's dialogs, the native window.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use eframe::egui;
use travlab_core::io::SCENE_EXTENSIONS;
use travlab_core::scene::Label;

use super::types::{Caps, Control, Inbox, Incoming, Post};
use crate::gui::workspace::document::Document;
use crate::gui::workspace::document_io::{self, Recovery};

pub const CAPS: Caps = Caps {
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

/// Seconds since 1970, for the age of an autosave.
pub fn unix_now_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Unsaved labels are autosaved this often, in seconds.
pub const AUTOSAVE_SECS: f64 = 60.0;

/// Runs `work` off the UI thread.
pub fn spawn(work: impl FnOnce() + Send + 'static) {
    std::thread::spawn(work);
}

/// The threads jobs compute on: rayon's pool, every core.
pub fn worker_threads() -> Option<u32> {
    u32::try_from(rayon::current_num_threads()).ok()
}

/// Nothing to say of the desktop's threads.
pub fn threads_note() -> Option<String> {
    None
}

/// A job's worker: a thread of its own.
pub struct Worker {
    control: Arc<Control>,
}

impl Worker {
    /// Runs the job `kind` on `request` in a new thread, where `serve`
    /// begins and drives it (on rayon's pool, threaded or not).
    pub fn start(
        kind: &str,
        _threaded: bool,
        request: Vec<u8>,
        post: Post,
        serve: impl FnOnce(&str, &[u8], Post, Arc<Control>) + Send + 'static,
    ) -> Worker {
        let control = Arc::new(Control::default());
        let theirs = control.clone();
        let kind = kind.to_string();
        std::thread::spawn(move || serve(&kind, &request, post, theirs));
        Worker { control }
    }

    pub fn set_paused(&self, paused: bool) {
        self.control.set_paused(paused);
    }

    pub fn cancel(&self) {
        self.control.cancel();
    }
}

/// Steps a job to its end on this thread, waiting while it is paused.
pub fn drive(mut step: Box<dyn FnMut() -> bool>, control: Arc<Control>, end: Box<dyn FnOnce()>) {
    loop {
        while control.is_paused() && !control.is_cancelled() {
            std::thread::sleep(Duration::from_millis(50));
        }
        if !step() {
            break;
        }
    }
    end();
}

/// Automation is for the browser's page (`?automation`); the desktop's
/// tests drive the app with egui_kittest.
pub fn automation(_ctx: &egui::Context) -> bool {
    false
}

pub fn publish_state(_state: &str) {}

/// Files the page fetches at load; the desktop finds the bundled model
/// by path.
pub fn open_bundled(_inbox: &Inbox, _ctx: &egui::Context) {}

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

/// A model folder's `model.json`, into `inbox`.
pub fn pick_model(inbox: &Inbox, ctx: &egui::Context) {
    if let Some(path) = rfd::FileDialog::new()
        .add_filter("model.json", &["json"])
        .set_title("A model's model.json")
        .pick_file()
    {
        inbox.push(Incoming::Path(path));
    }
    ctx.request_repaint();
}

/// Saves `bytes` as `name` where the user picks.
pub fn download(name: &str, bytes: &[u8]) -> Result<(), String> {
    let Some(path) = rfd::FileDialog::new().set_file_name(name).save_file() else {
        return Ok(());
    };
    travlab_core::io::write_atomic(&path, |w| {
        w.write_all(bytes)
            .map_err(|e| travlab_core::io::FormatError::new(e.to_string()))
    })
    .map_err(|e| e.to_string())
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

/// A sequence's scan is left: its labels are saved beside it.
pub fn keep_scan_labels(doc: &mut Document) -> Result<Option<String>, String> {
    save_labels(doc)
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

/// An autosave of `doc` newer than its saved labels.
pub fn find_autosave(doc: &Document) -> Option<Recovery> {
    document_io::newer_autosave(doc)
}

/// The labels of `recovery`, for `doc`.
/// The desktop finds autosaves as it opens a scene (`find_autosave`).
pub fn take_found_autosaves() -> Vec<(PathBuf, Recovery)> {
    Vec::new()
}

/// The desktop's autosave fails or not at once (`autosave`).
pub fn take_refused_autosaves() -> Vec<(PathBuf, Option<String>)> {
    Vec::new()
}

pub fn read_autosave(doc: &Document, recovery: &Recovery) -> Result<Vec<Label>, String> {
    document_io::read_recovery(doc, recovery).map_err(|e| e.to_string())
}

/// Drops an autosave the user chose not to recover.
pub fn discard_autosave(recovery: &Recovery) -> Result<(), String> {
    std::fs::remove_file(&recovery.path).map_err(|e| format!("{}: {e}", recovery.path.display()))
}

/// A folder the user picks.
pub fn pick_folder(title: &str) -> Option<PathBuf> {
    rfd::FileDialog::new().set_title(title).pick_folder()
}

/// A folder the user picks (a sequence of scans, or a scene set), opened
/// at the next frame.
pub fn pick_folder_to(inbox: &Inbox, _ctx: &egui::Context, title: &str) {
    if let Some(dir) = pick_folder(title) {
        inbox.push(Incoming::Path(dir));
    }
}

/// Reads a file of a folder known by its listing (on the desktop, where
/// folders are opened by path, only for symmetry with the browser's).
pub fn read_listed(path: &Path, inbox: &Inbox, ctx: &egui::Context) {
    let bytes = std::fs::read(path).map_err(|e| e.to_string());
    let labels = travlab_core::io::is_kitti_path(path)
        .then(|| travlab_core::io::kitti::label_path_for(path))
        .flatten()
        .and_then(|p| std::fs::read(p).ok());
    inbox.push(Incoming::Listed {
        path: path.to_path_buf(),
        bytes,
        labels,
    });
    ctx.request_repaint();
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
