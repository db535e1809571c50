//! The panels that hold logic of their own, driven through egui_kittest:
//! message toasts and the message log, the help window's key names.

use eframe::egui::Key;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use travlab_app::gui::TravlabApp;
use travlab_app::gui::messages::{MAX_TOASTS, TOAST_SECS};

/// The app with no scene open, in a window of the default size.
fn harness<'a>() -> Harness<'a, TravlabApp> {
    let app = TravlabApp::new(false);
    Harness::new_ui_state(|ui, app: &mut TravlabApp| app.ui(ui), app)
}

/// Runs frames until `secs` of the app's time have passed.
fn wait(h: &mut Harness<'_, TravlabApp>, secs: f64) {
    let start = h.ctx.input(|i| i.time);
    while h.ctx.input(|i| i.time) - start < secs {
        h.step();
    }
}

#[test]
fn toasts_are_few_then_fold_into_the_message_log() {
    let mut h = harness();
    for i in 0..5 {
        h.state_mut().info(format!("message {i}"));
    }
    h.run();
    // The status bar shows the last message too.
    let count = |h: &Harness<'_, TravlabApp>, i: usize| {
        h.query_all_by_label(&format!("message {i}")).count() - usize::from(i == 4)
    };
    for i in 0..5 {
        assert_eq!(
            count(&h, i),
            usize::from(i >= 5 - MAX_TOASTS),
            "message {i}: only the newest {MAX_TOASTS} are toasts"
        );
    }
    wait(&mut h, TOAST_SECS + 0.5);
    h.run();
    assert_eq!(count(&h, 4), 0, "a toast goes after its time");
    h.get_by_label("Messages (5)").click();
    h.run();
    assert!(h.state().panels.message_log.open, "the log opens");
    for i in 0..5 {
        assert_eq!(count(&h, i), 1, "message {i} is in the log");
    }
    h.get_by_label("Clear").click();
    h.run();
    assert!(h.state().messages.is_empty(), "the log clears");
}

#[test]
fn help_names_the_bracket_keys_by_their_characters() {
    let mut h = harness();
    h.key_press(Key::F1);
    h.run();
    assert!(h.state().panels.show_help, "F1 opens the help");
    assert!(h.query_by_label("[").is_some(), "the help lists [");
    assert!(h.query_by_label("]").is_some(), "the help lists ]");
    assert!(h.query_by_label("OpenBracket").is_none());
}
