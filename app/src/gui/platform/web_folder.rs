//! Folders in a browser: picked (`<input webkitdirectory>`) or dropped
//! (their entries walked through `webkitGetAsEntry`). The page keeps each
//! file's handle and reads its bytes only when the app asks for that file,
//! so a sequence of a thousand scans costs nothing until it is walked.

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use eframe::egui;
use eframe::wasm_bindgen::{JsCast, JsValue, closure::Closure};
use wasm_bindgen_futures::JsFuture;

use super::types::{Inbox, Incoming};

thread_local! {
    /// Every file of the folders given so far, by its path (`top/...`).
    static FILES: RefCell<HashMap<PathBuf, web_sys::File>> = RefCell::new(HashMap::new());
    /// The names of folders just dropped: eframe hears each as a file it
    /// cannot read, which is not an error to show.
    static DROPPED_DIRS: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
    static DROP_LISTENING: Cell<bool> = const { Cell::new(false) };
}

fn js(e: JsValue) -> String {
    e.as_string().unwrap_or_else(|| format!("{e:?}"))
}

/// The browser's folder picker; the folder arrives through `inbox`.
pub fn pick_folder_to(inbox: &Inbox, ctx: &egui::Context, _title: &str) {
    let Some(document) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    let Ok(input) = document
        .create_element("input")
        .map(|e| e.unchecked_into::<web_sys::HtmlInputElement>())
    else {
        return;
    };
    input.set_type("file");
    input.set_webkitdirectory(true);
    input.set_multiple(true);
    let _ = input.style().set_property("display", "none");
    if let Some(body) = document.body() {
        let _ = body.append_child(&input);
    }
    let (inbox, ctx) = (inbox.clone(), ctx.clone());
    let picked = input.clone();
    let on_change = Closure::once_into_js(move || {
        let mut files = Vec::new();
        if let Some(list) = picked.files() {
            for i in 0..list.length() {
                let Some(file) = list.get(i) else { continue };
                let relative = js_sys::Reflect::get(&file, &"webkitRelativePath".into())
                    .ok()
                    .and_then(|v| v.as_string())
                    .filter(|p| !p.is_empty())
                    .unwrap_or_else(|| file.name());
                files.push((PathBuf::from(relative), file));
            }
        }
        picked.remove();
        wasm_bindgen_futures::spawn_local(async move {
            if let Some(folder) = take_folder(files).await {
                inbox.push(folder);
                ctx.request_repaint();
            }
        });
    });
    let _ = input.add_event_listener_with_callback("change", on_change.unchecked_ref());
    input.click();
}

/// Keeps `files` (all under one top folder) and says what the folder
/// holds: its paths and its top's `.toml` texts.
async fn take_folder(files: Vec<(PathBuf, web_sys::File)>) -> Option<Incoming> {
    let root = files
        .first()?
        .0
        .components()
        .next()
        .map(|c| PathBuf::from(c.as_os_str()))?;
    let mut texts = Vec::new();
    for (path, file) in &files {
        let at_top = path.parent() == Some(root.as_path());
        if at_top
            && path.extension().is_some_and(|e| e == "toml")
            && let Ok(text) = JsFuture::from(file.text()).await
        {
            texts.push((path.clone(), text.as_string().unwrap_or_default()));
        }
    }
    let paths = files.iter().map(|(p, _)| p.clone()).collect();
    FILES.with(|f| f.borrow_mut().extend(files));
    Some(Incoming::Folder {
        root,
        files: paths,
        texts,
    })
}

/// From the first frame on: folders dropped on the page are walked here
/// (eframe takes only the files of a drop).
pub fn listen_for_folder_drops(inbox: &Inbox, ctx: &egui::Context) {
    if DROP_LISTENING.with(|l| l.replace(true)) {
        return;
    }
    let Some(window) = web_sys::window() else {
        return;
    };
    let (inbox, ctx) = (inbox.clone(), ctx.clone());
    let on_drop = Closure::<dyn FnMut(web_sys::DragEvent)>::new(move |e: web_sys::DragEvent| {
        let Some(transfer) = e.data_transfer() else {
            return;
        };
        // The entries are readable only while the drop event is handled.
        let items = transfer.items();
        let mut dirs = Vec::new();
        for i in 0..items.length() {
            let Some(entry) = items
                .get(i)
                .and_then(|it| it.webkit_get_as_entry().ok().flatten())
            else {
                continue;
            };
            if entry.is_directory() {
                DROPPED_DIRS.with(|d| d.borrow_mut().push(entry.name()));
                dirs.push(entry.unchecked_into::<web_sys::FileSystemDirectoryEntry>());
            }
        }
        for dir in dirs {
            let (inbox, ctx) = (inbox.clone(), ctx.clone());
            wasm_bindgen_futures::spawn_local(async move {
                let name = dir.name();
                let folder = match walk(dir).await {
                    Ok(files) if files.is_empty() => Err("the folder is empty".to_string()),
                    Ok(files) => take_folder(files).await.ok_or_else(String::new),
                    Err(e) => Err(e),
                };
                inbox.push(folder.unwrap_or_else(|e| Incoming::Bytes {
                    name,
                    bytes: Err(format!("cannot read the folder: {e}")),
                }));
                ctx.request_repaint();
            });
        }
    });
    // In the capture phase, so it sees the drop before eframe's canvas does.
    let _ = window.add_event_listener_with_callback_and_bool(
        "drop",
        on_drop.as_ref().unchecked_ref(),
        true,
    );
    on_drop.forget();
}

/// Whether a dropped file eframe passes on is one of the folders walked.
pub fn is_dropped_folder(name: &str) -> bool {
    DROPPED_DIRS.with(|d| {
        let mut d = d.borrow_mut();
        let found = d.iter().position(|n| n == name);
        found.map(|i| d.swap_remove(i)).is_some()
    })
}

/// Every file under `dir`, with its path from `dir`'s name on.
async fn walk(
    dir: web_sys::FileSystemDirectoryEntry,
) -> Result<Vec<(PathBuf, web_sys::File)>, String> {
    let mut files = Vec::new();
    let mut stack = vec![(PathBuf::from(dir.name()), dir)];
    while let Some((at, dir)) = stack.pop() {
        let reader = dir.create_reader();
        // readEntries gives a batch at a time (Chromium: 100) until an empty one.
        loop {
            let batch = read_entries(&reader).await?;
            if batch.length() == 0 {
                break;
            }
            for entry in batch.iter() {
                let entry = entry.unchecked_into::<web_sys::FileSystemEntry>();
                let path = at.join(entry.name());
                if entry.is_directory() {
                    stack.push((path, entry.unchecked_into()));
                } else if entry.is_file() {
                    files.push((path, file_of(entry.unchecked_into()).await?));
                }
            }
        }
    }
    Ok(files)
}

async fn read_entries(
    reader: &web_sys::FileSystemDirectoryReader,
) -> Result<js_sys::Array, String> {
    let mut asked = Ok(());
    let promise = js_sys::Promise::new(&mut |resolve, reject| {
        asked =
            reader.read_entries_with_callback_and_error_callback(&resolve, reject.unchecked_ref());
    });
    asked.map_err(js)?;
    JsFuture::from(promise)
        .await
        .map(|a| a.unchecked_into())
        .map_err(js)
}

async fn file_of(entry: web_sys::FileSystemFileEntry) -> Result<web_sys::File, String> {
    let promise = js_sys::Promise::new(&mut |resolve, reject| {
        entry.file_with_callback_and_error_callback(&resolve, reject.unchecked_ref());
    });
    JsFuture::from(promise)
        .await
        .map(|f| f.unchecked_into())
        .map_err(js)
}

/// Reads file `path` of a folder given earlier into `inbox` (a
/// SemanticKITTI scan with its `.label`, when the folder has one).
pub fn read_listed(path: &Path, inbox: &Inbox, ctx: &egui::Context) {
    let file = FILES.with(|f| f.borrow().get(path).cloned());
    let labels = travlab_core::io::is_kitti_path(path)
        .then(|| {
            let candidates = travlab_core::io::kitti::label_paths_for(path);
            FILES.with(|f| {
                let f = f.borrow();
                candidates.iter().find_map(|p| f.get(p).cloned())
            })
        })
        .flatten();
    let (inbox, ctx, path) = (inbox.clone(), ctx.clone(), path.to_path_buf());
    wasm_bindgen_futures::spawn_local(async move {
        let bytes = match file {
            Some(f) => bytes_of(&f).await,
            None => Err("not in an opened folder".to_string()),
        };
        let labels = match labels {
            Some(l) => bytes_of(&l).await.ok(),
            None => None,
        };
        inbox.push(Incoming::Listed {
            path,
            bytes,
            labels,
        });
        ctx.request_repaint();
    });
}

async fn bytes_of(file: &web_sys::File) -> Result<Vec<u8>, String> {
    let buffer = JsFuture::from(file.array_buffer()).await.map_err(js)?;
    Ok(js_sys::Uint8Array::new(&buffer).to_vec())
}
