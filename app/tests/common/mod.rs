//! What the GUI tests share: the app in a harness, its labels, and waiting
//! on a background job.

use std::time::{Duration, Instant};

use eframe::egui::Vec2;
use egui_kittest::Harness;
use travlab_app::gui::TravlabApp;
use travlab_core::scene::Label;

pub fn harness<'a>() -> Harness<'a, TravlabApp> {
    Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .build_ui_state(
            |ui, app: &mut TravlabApp| app.ui(ui),
            TravlabApp::new(false),
        )
}

pub fn labels(h: &Harness<'_, TravlabApp>) -> Vec<Label> {
    h.state().document().unwrap().scene.labels.clone()
}

/// Runs frames until `done`, or fails after `secs`.
pub fn wait_for(
    h: &mut Harness<'_, TravlabApp>,
    secs: u64,
    what: &str,
    done: impl Fn(&TravlabApp) -> bool,
) {
    let start = Instant::now();
    while !done(h.state()) {
        assert!(
            start.elapsed() < Duration::from_secs(secs),
            "{what}: {:?}",
            h.state().messages
        );
        std::thread::sleep(Duration::from_millis(30));
        h.step();
    }
    h.step();
}
