//! A browser's autosaves in IndexedDB: one record a scene, its labels as
//! bytes (one a point), written off the frame. The page keeps the index
//! (key to when each was written) in memory, read once at load, and each
//! record's bytes until they are stored: a write the browser refuses (its
//! storage full) costs nothing on screen, and a scan left meanwhile is
//! offered back from memory. What an older page kept in `localStorage`
//! (labels as hex text) moves here once.

use std::cell::RefCell;
use std::collections::{HashMap, HashSet};
use std::path::PathBuf;

use eframe::egui;
use eframe::wasm_bindgen::{JsCast, JsValue, closure::Closure};
use travlab_core::scene::Label;
use wasm_bindgen_futures::JsFuture;
use web_sys::{IdbDatabase, IdbRequest, IdbTransaction, IdbTransactionMode};

use crate::gui::workspace::document_io::Recovery;
use crate::gui::workspace::label_text;

const DB: &str = "travlab";
/// Key to when the record was written (seconds since 1970).
const META: &str = "meta";
/// Key to the labels: a `Uint8Array`, or the hex text a migrated
/// `localStorage` record was.
const LABELS: &str = "labels";
/// `localStorage`'s autosave keys began so, as ours do.
pub const PREFIX: &str = "travlab.autosave/";

#[derive(Default)]
struct Store {
    db: Option<IdbDatabase>,
    /// Why there is no database, once that is known.
    unavailable: Option<String>,
    loaded: bool,
    /// Every record's time, stored or still in memory.
    meta: HashMap<String, f64>,
    /// Labels not yet stored (or refused), and records read for a recovery.
    held: HashMap<String, JsValue>,
    /// Documents (by source) asked about before the index was read.
    asked: Vec<(String, PathBuf)>,
    /// Recoveries found since the shell last took them.
    found: Vec<(PathBuf, Recovery)>,
    /// Writes refused since the shell last took them: the document and,
    /// the first time in a row for its key, the line to show.
    refused: Vec<(PathBuf, Option<String>)>,
    /// Keys whose last write was refused.
    failing: HashSet<String>,
    /// The page's context: news that comes between frames asks for one,
    /// or an idle page would not show it until the next input.
    ctx: Option<egui::Context>,
}

thread_local! {
    static STORE: RefCell<Store> = RefCell::default();
}

fn with<T>(f: impl FnOnce(&mut Store) -> T) -> T {
    STORE.with(|s| f(&mut s.borrow_mut()))
}

/// A frame soon, for what a write or a read left for the shell.
fn wake() {
    if let Some(ctx) = with(|s| s.ctx.clone()) {
        ctx.request_repaint();
    }
}

fn js_text(e: &JsValue) -> String {
    if let Some(ex) = e.dyn_ref::<web_sys::DomException>() {
        return match ex.name().as_str() {
            "QuotaExceededError" => "the browser's storage is full".into(),
            name => format!("{name}: {}", ex.message()),
        };
    }
    e.as_string().unwrap_or_else(|| format!("{e:?}"))
}

/// The request's result once it succeeds, or its error.
async fn settled(req: &IdbRequest) -> Result<JsValue, String> {
    let promise = js_sys::Promise::new(&mut |resolve, reject| {
        let done = req.clone();
        let ok = Closure::once_into_js(move |_: JsValue| {
            let _ = resolve.call1(&JsValue::NULL, &done.result().unwrap_or(JsValue::UNDEFINED));
        });
        let failed = req.clone();
        let err = Closure::once_into_js(move |_: JsValue| {
            let e = failed
                .error()
                .ok()
                .flatten()
                .map_or(JsValue::NULL, JsValue::from);
            let _ = reject.call1(&JsValue::NULL, &e);
        });
        req.set_onsuccess(Some(ok.unchecked_ref()));
        req.set_onerror(Some(err.unchecked_ref()));
    });
    JsFuture::from(promise).await.map_err(|e| js_text(&e))
}

/// The transaction's end: complete, or why it was aborted.
async fn committed(tx: &IdbTransaction) -> Result<(), String> {
    let promise = js_sys::Promise::new(&mut |resolve, reject| {
        let ok = Closure::once_into_js(move |_: JsValue| {
            let _ = resolve.call0(&JsValue::NULL);
        });
        let aborted = tx.clone();
        let err = Closure::once_into_js(move |_: JsValue| {
            let e = aborted.error().map_or(JsValue::NULL, JsValue::from);
            let _ = reject.call1(&JsValue::NULL, &e);
        });
        tx.set_oncomplete(Some(ok.unchecked_ref()));
        tx.set_onabort(Some(err.unchecked_ref()));
    });
    JsFuture::from(promise)
        .await
        .map(|_| ())
        .map_err(|e| js_text(&e))
}

async fn open_db() -> Result<IdbDatabase, String> {
    let factory = web_sys::window()
        .ok_or("no window")?
        .indexed_db()
        .map_err(|e| js_text(&e))?
        .ok_or("this browser keeps no IndexedDB")?;
    let req = factory.open_with_u32(DB, 1).map_err(|e| js_text(&e))?;
    let upgrading = req.clone();
    let upgrade = Closure::once_into_js(move |_: JsValue| {
        if let Ok(db) = upgrading.result().and_then(|r| r.dyn_into::<IdbDatabase>()) {
            for name in [META, LABELS] {
                let _ = db.create_object_store(name);
            }
        }
    });
    req.set_onupgradeneeded(Some(upgrade.unchecked_ref()));
    settled(&req)
        .await?
        .dyn_into::<IdbDatabase>()
        .map_err(|_| "not a database".into())
}

fn transaction(db: &IdbDatabase, mode: IdbTransactionMode) -> Result<IdbTransaction, String> {
    let names = js_sys::Array::of2(&META.into(), &LABELS.into());
    db.transaction_with_str_sequence_and_mode(&names, mode)
        .map_err(|e| js_text(&e))
}

/// Opens the database, moves `localStorage`'s autosaves into it and reads
/// the index; documents asked about meanwhile are looked for then.
pub async fn load(ctx: egui::Context) {
    with(|s| s.ctx = Some(ctx));
    match open_db().await {
        Ok(db) => {
            migrate(&db).await;
            let meta = read_index(&db).await.unwrap_or_default();
            with(|s| {
                s.meta.extend(meta);
                s.db = Some(db);
            });
        }
        Err(e) => with(|s| s.unavailable = Some(e)),
    }
    let asked = with(|s| {
        s.loaded = true;
        std::mem::take(&mut s.asked)
    });
    for (key, source) in asked {
        look_for(key, source);
    }
}

async fn read_index(db: &IdbDatabase) -> Result<Vec<(String, f64)>, String> {
    let tx = transaction(db, IdbTransactionMode::Readonly)?;
    let store = tx.object_store(META).map_err(|e| js_text(&e))?;
    let keys = settled(&store.get_all_keys().map_err(|e| js_text(&e))?).await?;
    let values = settled(&store.get_all().map_err(|e| js_text(&e))?).await?;
    let (keys, values) = (js_sys::Array::from(&keys), js_sys::Array::from(&values));
    Ok(keys
        .iter()
        .zip(values.iter())
        .filter_map(|(k, v)| Some((k.as_string()?, v.as_f64()?)))
        .collect())
}

/// `localStorage`'s autosaves (hex text), each into the database and out
/// of `localStorage` once stored.
async fn migrate(db: &IdbDatabase) {
    let Some(local) = web_sys::window().and_then(|w| w.local_storage().ok().flatten()) else {
        return;
    };
    let keys: Vec<String> = (0..local.length().unwrap_or(0))
        .filter_map(|i| local.key(i).ok().flatten())
        .filter(|k| k.starts_with(PREFIX))
        .collect();
    for key in keys {
        let Some(text) = local.get_item(&key).ok().flatten() else {
            continue;
        };
        let Some(modified_s) = label_text::modified_s(&text) else {
            continue;
        };
        if write(db, &key, modified_s, &JsValue::from_str(&text))
            .await
            .is_ok()
        {
            let _ = local.remove_item(&key);
        }
    }
}

async fn write(
    db: &IdbDatabase,
    key: &str,
    modified_s: f64,
    labels: &JsValue,
) -> Result<(), String> {
    let tx = transaction(db, IdbTransactionMode::Readwrite)?;
    let put = |store: &str, value: &JsValue| {
        tx.object_store(store)
            .and_then(|s| s.put_with_key(value, &JsValue::from_str(key)))
            .map_err(|e| js_text(&e))
    };
    put(LABELS, labels)?;
    put(META, &JsValue::from_f64(modified_s))?;
    committed(&tx).await
}

/// Keeps `labels` of the document from `source` under `key`: in memory at
/// once, in the database off the frame. A refusal reaches [`take_refused`].
pub fn put(key: &str, source: PathBuf, modified_s: f64, labels: &[Label]) -> Result<(), String> {
    let bytes: Vec<u8> = labels.iter().map(|l| *l as u8).collect();
    let value: JsValue = js_sys::Uint8Array::from(bytes.as_slice()).into();
    let db = with(|s| {
        s.meta.insert(key.to_string(), modified_s);
        s.held.insert(key.to_string(), value.clone());
        s.db.clone().ok_or_else(|| {
            s.unavailable
                .clone()
                .unwrap_or_else(|| "the page's storage is not open yet".into())
        })
    })?;
    let key = key.to_string();
    wasm_bindgen_futures::spawn_local(async move {
        let result = write(&db, &key, modified_s, &value).await;
        with(|s| match result {
            Ok(()) => {
                s.failing.remove(&key);
                // Stored: memory holds it no more, unless newer labels came.
                if s.held.get(&key).is_some_and(|v| *v == value) {
                    s.held.remove(&key);
                }
            }
            Err(e) => {
                let first = s.failing.insert(key.clone());
                s.refused.push((source, first.then_some(e)));
            }
        });
        wake();
    });
    Ok(())
}

/// Looks for an autosave of the document from `source`; one found reaches
/// [`take_found`] once its labels are in memory.
pub fn look_for(key: String, source: PathBuf) {
    let (db, modified_s) = match with(|s| {
        if !s.loaded {
            s.asked.push((key.clone(), source.clone()));
            return None;
        }
        let modified_s = *s.meta.get(&key)?;
        if s.held.contains_key(&key) {
            s.found.push((source.clone(), recovery(&key, modified_s)));
            return None;
        }
        Some((s.db.clone()?, modified_s))
    }) {
        Some(found) => found,
        None => return,
    };
    wasm_bindgen_futures::spawn_local(async move {
        let read = async {
            let tx = transaction(&db, IdbTransactionMode::Readonly)?;
            let store = tx.object_store(LABELS).map_err(|e| js_text(&e))?;
            settled(
                &store
                    .get(&JsValue::from_str(&key))
                    .map_err(|e| js_text(&e))?,
            )
            .await
        };
        if let Ok(value) = read.await
            && !value.is_undefined()
        {
            with(|s| {
                s.held.insert(key.clone(), value);
                s.found.push((source, recovery(&key, modified_s)));
            });
            wake();
        }
    });
}

fn recovery(key: &str, modified_s: f64) -> Recovery {
    Recovery {
        path: PathBuf::from(key),
        modified_s,
    }
}

/// The labels a found recovery holds, which must be of `points` points.
pub fn labels(recovery: &Recovery, points: usize) -> Result<Vec<Label>, String> {
    let key = recovery.path.to_string_lossy().into_owned();
    let value = with(|s| s.held.get(&key).cloned())
        .ok_or_else(|| format!("{key}: gone from the page's storage"))?;
    if let Some(text) = value.as_string() {
        return label_text::from_text(&text, points);
    }
    let bytes = js_sys::Uint8Array::new(&value).to_vec();
    if bytes.len() != points {
        return Err(format!(
            "they are of {} points, the scan has {points}",
            bytes.len()
        ));
    }
    bytes
        .iter()
        .map(|&b| Label::from_u8(b).ok_or_else(|| format!("label value {b}")))
        .collect()
}

/// Forgets the record, in memory and in the database.
pub fn discard(recovery: &Recovery) {
    let key = recovery.path.to_string_lossy().into_owned();
    let db = with(|s| {
        s.meta.remove(&key);
        s.held.remove(&key);
        s.db.clone()
    });
    if let Some(db) = db
        && let Ok(tx) = transaction(&db, IdbTransactionMode::Readwrite)
    {
        for name in [META, LABELS] {
            let _ = tx
                .object_store(name)
                .and_then(|s| s.delete(&JsValue::from_str(&key)));
        }
    }
}

pub fn take_found() -> Vec<(PathBuf, Recovery)> {
    with(|s| std::mem::take(&mut s.found))
}

pub fn take_refused() -> Vec<(PathBuf, Option<String>)> {
    with(|s| std::mem::take(&mut s.refused))
}
