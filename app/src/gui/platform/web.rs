//! The browser: one thread for the page and a web worker for each job, no
//! paths (files come as bytes, labels and models leave as downloads),
//! autosave to the page's storage (IndexedDB: `web_store`), no Rerun SDK.

use std::cell::{Cell, RefCell};
use std::path::PathBuf;
use std::sync::Arc;

use eframe::egui;
use eframe::wasm_bindgen::{JsCast, JsValue, closure::Closure};
use travlab_core::io::SCENE_EXTENSIONS;
use travlab_core::scene::Label;

use super::types::{
    Caps, Control, FromWorker, Inbox, Incoming, Post, Serve, ToWorker, decode, encode,
};
use crate::gui::workspace::document::Document;
use crate::gui::workspace::document_io::Recovery;

pub const CAPS: Caps = Caps {
    file_paths: false,
    rerun: false,
};

/// Unsaved labels go to the page's storage this soon after a stroke: a
/// closed tab loses at most this much.
pub const AUTOSAVE_SECS: f64 = 1.0;

/// The page's (or the worker's) clock, in milliseconds.
pub fn now_ms() -> f64 {
    js_sys::Reflect::get(&js_sys::global(), &"performance".into())
        .ok()
        .and_then(|p| p.dyn_into::<web_sys::Performance>().ok())
        .map_or(0.0, |p| p.now())
}

pub fn unix_now_s() -> f64 {
    js_sys::Date::now() / 1000.0
}

/// Runs `work` at once: the page has one thread (jobs that take long run
/// in a [`Worker`]).
pub fn spawn(work: impl FnOnce() + Send + 'static) {
    work();
}

/// A job's web worker (`worker.js`, the same wasm in a worker's scope).
pub struct Worker {
    worker: Option<web_sys::Worker>,
    post: Post,
    _on_message: Option<Closure<dyn FnMut(web_sys::MessageEvent)>>,
    _on_error: Option<Closure<dyn FnMut(JsValue)>>,
}

impl Worker {
    /// Starts a worker on the job `kind` of `request`; what it says reaches
    /// `post`. The worker's own module serves it (`_serve` is the desktop's,
    /// and is never compiled into the page's module). A job that is not
    /// `threaded` gets the single-threaded module, which starts sooner.
    pub fn start(
        kind: &str,
        threaded: bool,
        request: Vec<u8>,
        post: Post,
        _serve: impl FnOnce(&str, &[u8], Post, Arc<Control>) + Send + 'static,
    ) -> Worker {
        let opts = web_sys::WorkerOptions::new();
        opts.set_type(web_sys::WorkerType::Module);
        // `?threads=N` in the page's address caps the pool (web/bench.sh).
        let url = match (threaded, query_param("threads")) {
            (false, _) => "./worker.js?one".to_string(),
            (true, Some(n)) => format!("./worker.js?threads={}", n.trim()),
            (true, None) => "./worker.js".to_string(),
        };
        let Ok(worker) = web_sys::Worker::new_with_options(&url, &opts) else {
            web_sys::console::warn_1(&"travlab: cannot start a web worker".into());
            post(FromWorker::End);
            return Worker {
                worker: None,
                post,
                _on_message: None,
                _on_error: None,
            };
        };
        let heard = post.clone();
        let on_message =
            Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
                let bytes = js_sys::Uint8Array::new(&e.data()).to_vec();
                match decode::<FromWorker>(&bytes) {
                    Some(FromWorker::Threads(n)) => WORKER_THREADS.set(n),
                    Some(m) => heard(m),
                    None => {}
                }
            });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        // A worker that cannot load or dies ends its job.
        let ended = post.clone();
        let on_error = Closure::<dyn FnMut(JsValue)>::new(move |_| ended(FromWorker::End));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        let w = Worker {
            worker: Some(worker),
            post,
            _on_message: Some(on_message),
            _on_error: Some(on_error),
        };
        w.tell(&ToWorker::Start {
            kind: kind.to_string(),
            request,
        });
        w
    }

    fn tell(&self, m: &ToWorker) {
        if let Some(w) = &self.worker {
            let _ = w.post_message(&js_sys::Uint8Array::from(encode(m).as_slice()));
        }
    }

    pub fn set_paused(&self, paused: bool) {
        self.tell(&ToWorker::Pause(paused));
    }

    /// Asks the job to stop; a worker that has not stopped by
    /// [`CANCEL_GRACE_MS`] (its job hears only between steps, and a model
    /// run is one step) is stopped outright.
    pub fn cancel(&self) {
        self.tell(&ToWorker::Cancel);
        let (Some(worker), Some(window)) = (self.worker.clone(), web_sys::window()) else {
            return;
        };
        let post = self.post.clone();
        let stop = Closure::once_into_js(move || {
            worker.terminate();
            post(FromWorker::End);
        });
        let _ = window.set_timeout_with_callback_and_timeout_and_arguments_0(
            stop.unchecked_ref(),
            CANCEL_GRACE_MS,
        );
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        if let Some(w) = &self.worker {
            w.terminate();
        }
    }
}

/// How long a cancelled job may take to stop by itself.
const CANCEL_GRACE_MS: i32 = 3000;

thread_local! {
    /// The control of the job this worker runs.
    static CONTROL: RefCell<Option<Arc<Control>>> = const { RefCell::new(None) };
    /// The threads the last job's worker said it computes on (0: none said yet).
    static WORKER_THREADS: Cell<u32> = const { Cell::new(0) };
}

/// Whether the page is cross-origin isolated (served with COOP and COEP),
/// which a worker's threads need (shared memory).
pub fn cross_origin_isolated() -> bool {
    js_sys::Reflect::get(&js_sys::global(), &"crossOriginIsolated".into())
        .ok()
        .and_then(|v| v.as_bool())
        .unwrap_or(false)
}

/// The threads jobs compute on, once a worker has said (`worker.js`
/// starts a pool on every core where the page is isolated).
pub fn worker_threads() -> Option<u32> {
    Some(WORKER_THREADS.get()).filter(|n| *n > 0)
}

/// The status bar's word on the jobs' threads: why there is one, or how
/// many there are.
pub fn threads_note() -> Option<String> {
    if !cross_origin_isolated() {
        return Some("jobs on 1 thread: the page is not cross-origin isolated (WEB.md)".into());
    }
    worker_threads().map(|n| match n {
        1 => "jobs on 1 thread".to_string(),
        n => format!("jobs on {n} threads"),
    })
}

/// Tells the page `m`, from a worker.
fn post_to_page(m: &FromWorker) {
    let scope = js_sys::global().unchecked_into::<web_sys::DedicatedWorkerGlobalScope>();
    let _ = scope.post_message(&js_sys::Uint8Array::from(encode(m).as_slice()));
}

/// In a worker: a message from the page (its first starts the job).
pub fn worker_message(bytes: &[u8], serve: Serve) {
    let Some(m) = decode::<ToWorker>(bytes) else {
        return;
    };
    // A panic aborts the module (no unwinding in wasm32): the page hears
    // why before the worker stops.
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            let at = info.location().map_or(String::new(), |l| {
                let file = l.file().rsplit("/src/").next().unwrap_or(l.file());
                format!(", at {file}:{}", l.line())
            });
            let said = info.payload_as_str().unwrap_or("no message");
            let why = format!("{said}{at}").replace('\n', " ");
            web_sys::console::error_1(&format!("travlab worker: {why}").into());
            post_to_page(&FromWorker::Panicked(why));
        }))
    });
    let control = CONTROL.with(|c| c.borrow_mut().get_or_insert_with(Arc::default).clone());
    match m {
        ToWorker::Start { kind, request } => {
            let post: Post = Arc::new(|m: FromWorker| post_to_page(&m));
            let threads = u32::try_from(rayon::current_num_threads()).unwrap_or(u32::MAX);
            post(FromWorker::Threads(threads));
            serve(&kind, &request, post, control);
        }
        ToWorker::Pause(p) => control.set_paused(p),
        ToWorker::Cancel => control.cancel(),
    }
}

/// A promise resolved after `ms` (0: at the worker's next turn, once the
/// messages that came meanwhile are handled).
async fn after_ms(ms: i32) {
    let promise = js_sys::Promise::new(&mut |resolve, _| {
        let scope = js_sys::global().unchecked_into::<web_sys::WorkerGlobalScope>();
        let _ = scope.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms);
    });
    let _ = wasm_bindgen_futures::JsFuture::from(promise).await;
}

/// Steps a job to its end, yielding to the worker's event loop between
/// steps so that pause and cancel are heard.
pub fn drive(mut step: Box<dyn FnMut() -> bool>, control: Arc<Control>, end: Box<dyn FnOnce()>) {
    wasm_bindgen_futures::spawn_local(async move {
        loop {
            while control.is_paused() && !control.is_cancelled() {
                after_ms(50).await;
            }
            if !step() {
                break;
            }
            after_ms(0).await;
        }
        end();
    });
}

/// The browser's file picker; the files arrive through `inbox`.
pub fn pick_scenes(inbox: &Inbox, ctx: &egui::Context) {
    pick_into(inbox, ctx, "scenes", &SCENE_EXTENSIONS);
}

/// A model's two files, picked together.
pub fn pick_model(inbox: &Inbox, ctx: &egui::Context) {
    pick_into(
        inbox,
        ctx,
        "model.json and model.safetensors",
        &["json", "safetensors"],
    );
}

fn pick_into(inbox: &Inbox, ctx: &egui::Context, what: &str, extensions: &[&str]) {
    let inbox = inbox.clone();
    let ctx = ctx.clone();
    let dialog = rfd::AsyncFileDialog::new().add_filter(what, extensions);
    wasm_bindgen_futures::spawn_local(async move {
        if let Some(files) = dialog.pick_files().await {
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

/// Files dropped on the page, read asynchronously into `inbox` (folders
/// dropped are walked apart: [`super::listen_for_folder_drops`]).
pub fn take_dropped(inbox: &Inbox, ctx: &egui::Context) {
    super::listen_for_folder_drops(inbox, ctx);
    for file in ctx.input(|i| i.raw.dropped_files.clone()) {
        if super::is_dropped_folder(&file.path().to_string_lossy()) {
            continue;
        }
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

/// The browser downloads `bytes` as `name`.
pub fn download(name: &str, bytes: &[u8]) -> Result<(), String> {
    let js = |e: JsValue| format!("{e:?}");
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let props = web_sys::BlobPropertyBag::new();
    props.set_type("application/octet-stream");
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &props).map_err(js)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(js)?;
    let a = document
        .create_element("a")
        .map_err(js)?
        .dyn_into::<web_sys::HtmlAnchorElement>()
        .map_err(|_| "no anchor")?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    let _ = web_sys::Url::revoke_object_url(&url);
    Ok(())
}

/// Downloads `doc`'s labels as `NAME.support.ply`; the page's autosave
/// keeps them too, for the next visit.
pub fn save_labels(doc: &mut Document) -> Result<Option<String>, String> {
    autosave(doc)?;
    let name = doc
        .support_path()
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let bytes = doc.support_bytes().map_err(|e| format!("not saved: {e}"))?;
    download(&name, &bytes).map_err(|e| format!("not saved: {e}"))?;
    doc.mark_saved();
    Ok(Some(format!("downloaded {name}")))
}

/// A sequence's scan is left: its labels stay in the page's storage (a
/// download a scan would flood the downloads), recovered when it is
/// opened again; Save downloads them.
pub fn keep_scan_labels(doc: &mut Document) -> Result<Option<String>, String> {
    autosave(doc).map_err(|e| format!("not moved on, the labels could not be kept: {e}"))?;
    Ok(Some(format!(
        "labels of {} kept in the page (Save downloads them)",
        doc.name()
    )))
}

/// The same download: the browser asks where, if it is set to.
pub fn save_labels_as(doc: &mut Document) -> Result<Option<String>, String> {
    save_labels(doc)
}

/// Where `doc`'s autosave lives in the page's storage.
fn autosave_key(doc: &Document) -> String {
    format!("{}{}", super::web_store::PREFIX, doc.source.display())
}

/// Keeps `doc`'s unsaved labels: in memory at once, in the page's
/// storage (IndexedDB) off the frame; a refusal comes back through
/// [`take_refused_autosaves`].
pub fn autosave(doc: &mut Document) -> Result<(), String> {
    if !doc.needs_autosave() {
        return Ok(());
    }
    super::web_store::put(
        &autosave_key(doc),
        doc.source.clone(),
        unix_now_s(),
        &doc.scene.labels,
    )?;
    doc.mark_autosaved();
    Ok(())
}

/// Looks for labels an earlier visit (or an earlier scan of a sequence)
/// left for `doc`; what is found comes through [`take_found_autosaves`].
pub fn find_autosave(doc: &Document) -> Option<Recovery> {
    super::web_store::look_for(autosave_key(doc), doc.source.clone());
    None
}

/// Autosaves found since the last frame, by their documents' sources.
pub fn take_found_autosaves() -> Vec<(PathBuf, Recovery)> {
    super::web_store::take_found()
}

/// Autosaves the browser refused since the last frame, by their
/// documents' sources, with the line to show (the first in a row).
pub fn take_refused_autosaves() -> Vec<(PathBuf, Option<String>)> {
    super::web_store::take_refused()
}

pub fn read_autosave(doc: &Document, recovery: &Recovery) -> Result<Vec<Label>, String> {
    super::web_store::labels(recovery, doc.scene.len())
        .map_err(|e| format!("{}: {e}", recovery.path.display()))
}

pub fn discard_autosave(recovery: &Recovery) -> Result<(), String> {
    super::web_store::discard(recovery);
    Ok(())
}

async fn fetch_bytes(url: &str) -> Result<Vec<u8>, String> {
    let js = |e: JsValue| format!("{url}: {e:?}");
    let window = web_sys::window().ok_or("no window")?;
    let response: web_sys::Response =
        wasm_bindgen_futures::JsFuture::from(window.fetch_with_str(url))
            .await
            .map_err(js)?
            .dyn_into()
            .map_err(js)?;
    if !response.ok() {
        return Err(format!("{url}: HTTP {}", response.status()));
    }
    let buffer = wasm_bindgen_futures::JsFuture::from(response.array_buffer().map_err(js)?)
        .await
        .map_err(js)?;
    Ok(js_sys::Uint8Array::new(&buffer).to_vec())
}

/// `sample/index.json`, written by `web/build.sh`.
#[derive(serde::Deserialize)]
struct SampleIndex {
    open: Vec<String>,
    model: Vec<String>,
    query: Vec<String>,
    train_toml: String,
}

/// The value of `key` in the page's address (`?scene=big.ply`).
fn query_param(key: &str) -> Option<String> {
    let search = web_sys::window()?.location().search().ok()?;
    search.trim_start_matches('?').split('&').find_map(|kv| {
        let (k, v) = kv.split_once('=')?;
        (k == key).then(|| js_sys::decode_uri_component(v).ok().map(String::from))?
    })
}

/// The bundled sample, fetched from the page's own folder: the scene to
/// draw first (or the one `?scene=URL` names), then the model, then the
/// query scenes training needs.
pub fn open_bundled(inbox: &Inbox, ctx: &egui::Context) {
    let inbox = inbox.clone();
    let ctx = ctx.clone();
    let asked = query_param("scene");
    wasm_bindgen_futures::spawn_local(async move {
        // The autosaves' index first, so that the first scene finds its own.
        super::web_store::load(ctx.clone()).await;
        if let Some(url) = &asked {
            let bytes = fetch_bytes(url).await;
            inbox.push(Incoming::Bytes {
                name: url.rsplit('/').next().unwrap_or(url).to_string(),
                bytes,
            });
            ctx.request_repaint();
        }
        let index = match fetch_bytes("sample/index.json").await.and_then(|b| {
            serde_json::from_slice::<SampleIndex>(&b).map_err(|e| format!("sample/index.json: {e}"))
        }) {
            Ok(i) => i,
            Err(e) => {
                web_sys::console::warn_1(&format!("travlab: no bundled sample ({e})").into());
                return;
            }
        };
        let open = if asked.is_some() {
            &[][..]
        } else {
            &index.open[..]
        };
        for name in open.iter().chain(&index.model) {
            let bytes = fetch_bytes(&format!("sample/{name}")).await;
            inbox.push(Incoming::Bytes {
                name: name.clone(),
                bytes,
            });
            ctx.request_repaint();
        }
        let mut scenes = Vec::new();
        for name in &index.query {
            match fetch_bytes(&format!("sample/{name}")).await {
                Ok(b) => scenes.push((name.clone(), b)),
                Err(e) => inbox.push(Incoming::Bytes {
                    name: name.clone(),
                    bytes: Err(e),
                }),
            }
        }
        let train_toml = match fetch_bytes(&format!("sample/{}", index.train_toml)).await {
            Ok(b) => String::from_utf8_lossy(&b).into_owned(),
            Err(_) => String::new(),
        };
        inbox.push(Incoming::SampleQuery { scenes, train_toml });
        ctx.request_repaint();
    });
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

/// Whether the page was opened for automation (`?automation` in its
/// address): then `window.travlab.widgets` lists the accessibility tree's
/// labelled widgets with their rectangles (in CSS pixels) every frame, and
/// `window.travlab.state` what the app holds, for a script to drive it as
/// a user would.
pub fn automation(ctx: &egui::Context) -> bool {
    let on = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .is_some_and(|s| s.contains("automation"));
    if on {
        ctx.enable_accesskit();
        ctx.add_plugin(Automation);
        let _ = js_sys::Reflect::set(&js_sys::global(), &"travlab".into(), &js_sys::Object::new());
    }
    on
}

/// Sets `window.travlab.state` to the JSON `state`.
pub fn publish_state(state: &str) {
    if let Ok(value) = js_sys::JSON::parse(state) {
        publish("state", &value);
    }
}

fn publish(key: &str, value: &JsValue) {
    if let Ok(t) = js_sys::Reflect::get(&js_sys::global(), &"travlab".into())
        && t.is_object()
    {
        let _ = js_sys::Reflect::set(&t, &key.into(), value);
    }
}

/// Copies the labelled widgets of each frame's accessibility tree to the page.
struct Automation;

impl egui::Plugin for Automation {
    fn debug_name(&self) -> &'static str {
        "travlab automation"
    }

    fn output_hook(&mut self, _ctx: &egui::Context, output: &mut egui::FullOutput) {
        let Some(update) = &output.platform_output.accesskit_update else {
            return;
        };
        let widgets = js_sys::Array::new();
        for (_, node) in &update.nodes {
            let Some(b) = node.bounds() else { continue };
            let value = node.numeric_value();
            let label = match (node.label(), value) {
                (Some(l), _) => l.to_string(),
                (None, Some(_)) => String::new(),
                (None, None) => continue,
            };
            let w = js_sys::Object::new();
            let set = |k: &str, v: JsValue| {
                let _ = js_sys::Reflect::set(&w, &k.into(), &v);
            };
            set("label", label.into());
            if let Some(v) = value {
                set("value", v.into());
            }
            set("role", format!("{:?}", node.role()).into());
            set("disabled", node.is_disabled().into());
            set("x", ((b.x0 + b.x1) / 2.0).into());
            set("y", ((b.y0 + b.y1) / 2.0).into());
            set("w", (b.x1 - b.x0).into());
            set("h", (b.y1 - b.y0).into());
            widgets.push(&w);
        }
        publish("widgets", &widgets);
    }
}
