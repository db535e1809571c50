//! travlab in the browser: starts the app's GUI in the page's canvas.
//!
//! Only the wasm32 build does anything; natively this crate is empty so the
//! workspace builds and tests on any machine.

#[cfg(target_arch = "wasm32")]
mod web {
    use eframe::wasm_bindgen::{self, JsCast, prelude::*};

    /// The window travlab-web shows until the app's GUI lands here.
    #[derive(Default)]
    struct WebApp;

    impl eframe::App for WebApp {
        fn ui(&mut self, ui: &mut eframe::egui::Ui, _frame: &mut eframe::Frame) {
            eframe::egui::CentralPanel::default().show(ui, |ui| {
                ui.heading("travlab");
            });
        }
    }

    /// Entry point: runs when the wasm module is loaded.
    #[wasm_bindgen(start)]
    pub fn start() {
        wasm_bindgen_futures::spawn_local(async {
            let document = web_sys::window()
                .and_then(|w| w.document())
                .expect("a document");
            let canvas = document
                .get_element_by_id("travlab_canvas")
                .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
                .expect("a canvas with id travlab_canvas");
            let result = eframe::WebRunner::new()
                .start(
                    canvas,
                    eframe::WebOptions::default(),
                    Box::new(|_cc| Ok(Box::new(WebApp))),
                )
                .await;
            if let Err(e) = result {
                web_sys::console::error_1(&format!("travlab failed to start: {e:?}").into());
            }
        });
    }
}
