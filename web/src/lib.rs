//! travlab in the browser: starts the app's GUI (the same as the desktop's)
//! in the page's canvas.
//!
//! Only the wasm32 build does anything; natively this crate is empty so the
//! workspace builds and tests on any machine.

#[cfg(target_arch = "wasm32")]
mod web {
    use eframe::wasm_bindgen::{self, JsCast, prelude::*};
    use travlab_app::gui::{DEPTH_BITS, EframeApp};

    /// Entry point: runs when the wasm module is loaded.
    #[wasm_bindgen(start)]
    pub fn start() {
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
}
