//! travlab in the browser, as two modules of this crate: the page's
//! (feature `page`) starts the app's GUI, the same as the desktop's, in the
//! page's canvas; the worker's (feature `worker`) runs the GUI's jobs (the
//! network) in a web worker, `worker.js` handing it the page's messages.
//! Apart, the page loads without the network's code and the worker without
//! the GUI's.
//!
//! Only the wasm32 build does anything; natively this crate is empty so the
//! workspace builds and tests on any machine.

/// The worker's pool of threads (`worker.js` starts it where the page is
/// cross-origin isolated).
#[cfg(all(target_arch = "wasm32", feature = "threads"))]
pub use wasm_bindgen_rayon::init_thread_pool;

#[cfg(target_arch = "wasm32")]
mod web {
    use eframe::wasm_bindgen::{self, prelude::*};

    /// The page's entry (`index.html` calls it once the module is loaded).
    #[cfg(feature = "page")]
    #[wasm_bindgen]
    pub fn start() {
        use eframe::wasm_bindgen::JsCast;
        use travlab_app::gui::{DEPTH_BITS, EframeApp};
        wasm_bindgen_futures::spawn_local(async {
            let Some(document) = web_sys::window().and_then(|w| w.document()) else {
                web_sys::console::error_1(&"travlab: no document".into());
                return;
            };
            let Some(canvas) = document
                .get_element_by_id("travlab_canvas")
                .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
            else {
                web_sys::console::error_1(&"travlab: no canvas with id travlab_canvas".into());
                return;
            };
            let options = eframe::WebOptions {
                depth_buffer: DEPTH_BITS,
                ..Default::default()
            };
            let result = eframe::WebRunner::new()
                .start(
                    canvas,
                    options,
                    Box::new(|cc| Ok(Box::new(EframeApp::new(cc)))),
                )
                .await;
            if let Err(e) = result {
                web_sys::console::error_1(&format!("travlab failed to start: {e:?}").into());
            }
        });
    }

    /// The worker's entry: one message from the page (`worker.js`).
    #[cfg(feature = "worker")]
    #[wasm_bindgen]
    pub fn worker_message(data: js_sys::Uint8Array) {
        use travlab_app::gui::{jobs::serve::serve, platform};
        platform::worker_message(&data.to_vec(), serve);
    }
}
