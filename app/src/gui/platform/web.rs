//! The browser: one thread, no paths (files come as bytes and labels leave
//! as downloads), no Rerun SDK.

use std::path::PathBuf;

use eframe::egui;
use travlab_core::io::SCENE_EXTENSIONS;

use super::types::{Caps, Inbox, Incoming};
use crate::gui::workspace::document::Document;

pub const CAPS: Caps = Caps {
    threads: false,
    file_paths: false,
    rerun: false,
};

/// Milliseconds from the page's start.
pub fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map(|p| p.now())
        .unwrap_or(0.0)
}

/// Runs `work` at once: a page has no threads of its own.
pub fn spawn(work: impl FnOnce() + Send + 'static) {
    work();
}

/// The browser's file picker; the files arrive through `inbox`.
pub fn pick_scenes(inbox: &Inbox, ctx: &egui::Context) {
    let inbox = inbox.clone();
    let ctx = ctx.clone();
    wasm_bindgen_futures::spawn_local(async move {
        if let Some(files) = rfd::AsyncFileDialog::new()
            .add_filter("scenes", &SCENE_EXTENSIONS)
            .pick_files()
            .await
        {
            for f in files {
                let bytes = f.read().await;
                inbox.push(Incoming::Bytes {
                    name: f.file_name(),
                    bytes: Ok(bytes),
                });
            }
            ctx.request_repaint();
        }
    });
}

/// Files dropped on the page, read asynchronously into `inbox`.
pub fn take_dropped(inbox: &Inbox, ctx: &egui::Context) {
    for file in ctx.input(|i| i.raw.dropped_files.clone()) {
        let inbox = inbox.clone();
        let ctx = ctx.clone();
        wasm_bindgen_futures::spawn_local(async move {
            let name = file.path().to_string_lossy().into_owned();
            let bytes = file.bytes_async().await;
            inbox.push(Incoming::Bytes { name, bytes });
            ctx.request_repaint();
        });
    }
}

/// Downloads `doc`'s labels as `NAME.support.ply`.
pub fn save_labels(doc: &mut Document) -> Result<Option<String>, String> {
    let name = doc
        .support_path()
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let bytes = doc.support_bytes().map_err(|e| format!("not saved: {e}"))?;
    wasm_bindgen_futures::spawn_local(async move {
        if let Some(handle) = rfd::AsyncFileDialog::new()
            .set_file_name(&name)
            .save_file()
            .await
        {
            let _ = handle.write(&bytes).await;
        }
    });
    doc.mark_saved();
    Ok(None)
}

/// The same download: the browser asks where.
pub fn save_labels_as(doc: &mut Document) -> Result<Option<String>, String> {
    save_labels(doc)
}

/// Nothing yet: the page has no files to write beside the scan.
pub fn autosave(_doc: &mut Document) -> Result<(), String> {
    Ok(())
}

pub fn pick_folder(_title: &str) -> Option<PathBuf> {
    None
}

pub fn pick_scene_set() -> Option<PathBuf> {
    None
}

/// Builds the app once the page has its GL context.
pub type AppFactory = Box<dyn FnOnce(&eframe::CreationContext<'_>) -> Box<dyn eframe::App>>;

/// The page starts the app itself (`web/`).
pub fn run_window(_title: &str, _depth_bits: u8, _make: AppFactory) -> anyhow::Result<()> {
    anyhow::bail!("in a browser the page starts the app (web/)")
}

/// Rerun's SDK does not build for the browser.
pub struct RerunLink;

impl RerunLink {
    pub fn default_url() -> String {
        String::new()
    }

    pub fn open(_url: Option<&str>, _doc: &Document) -> anyhow::Result<RerunLink> {
        anyhow::bail!("sending to Rerun needs the desktop app")
    }

    pub fn sync(
        &mut self,
        _doc: &Document,
        _bank: Option<&crate::bank::BankView>,
    ) -> anyhow::Result<()> {
        Ok(())
    }
}
