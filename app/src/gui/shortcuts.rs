//! Every keyboard shortcut, in one table that both the key handling and the
//! help window (F1) read, so the two cannot disagree.

use eframe::egui::{self, Key, KeyboardShortcut, Modifiers};

use crate::gui::view::colors::ColorMode;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    Open,
    OpenFolder,
    Save,
    SaveAs,
    Undo,
    Redo,
    Help,
    Navigate,
    Brush,
    Lasso,
    Grow,
    AcceptPredictions,
    ApplyPreview,
    CancelPreview,
    PaintPositive,
    PaintNegative,
    Erase,
    BrushSmaller,
    BrushBigger,
    PointsSmaller,
    PointsBigger,
    ResetView,
    TopView,
    SideView,
    VisibleOnly,
    Overwrite,
    HeightBand,
    Color(ColorMode),
    RunModel,
    CancelModel,
    ShowTraining,
    ShowProxies,
    ShowLabelNext,
    NextScene,
    PreviousScene,
}

impl Action {
    pub fn describe(self) -> String {
        match self {
            Action::Open => "open a scene or a scene set".into(),
            Action::OpenFolder => "open a folder: a sequence of scans, or a scene set".into(),
            Action::Save => "save labels to NAME.support.ply".into(),
            Action::SaveAs => "save labels as...".into(),
            Action::Undo => "undo the last stroke".into(),
            Action::Redo => "redo".into(),
            Action::Help => "this help".into(),
            Action::Navigate => "tool: navigate (left drag orbits)".into(),
            Action::Brush => "tool: brush".into(),
            Action::Lasso => "tool: lasso".into(),
            Action::Grow => {
                "tool: grow (brush seeds, similar connected points are previewed)".into()
            }
            Action::AcceptPredictions => {
                "preview the model's confident predictions as labels".into()
            }
            Action::ApplyPreview => "paint the preview (grown or accepted points)".into(),
            Action::CancelPreview => "drop the preview".into(),
            Action::PaintPositive => "paint positive (traversable)".into(),
            Action::PaintNegative => "paint negative (not traversable)".into(),
            Action::Erase => "erase labels".into(),
            Action::BrushSmaller => "smaller brush (also Ctrl + wheel)".into(),
            Action::BrushBigger => "bigger brush (also Ctrl + wheel)".into(),
            Action::PointsSmaller => "smaller points".into(),
            Action::PointsBigger => "bigger points".into(),
            Action::ResetView => "reset the view".into(),
            Action::TopView => "top view".into(),
            Action::SideView => "side view".into(),
            Action::VisibleOnly => "toggle: only visible points".into(),
            Action::Overwrite => "toggle: overwrite labels".into(),
            Action::HeightBand => "toggle: height band".into(),
            Action::Color(mode) => format!("colour by {}", mode.name()),
            Action::RunModel => "run the model on this scene".into(),
            Action::CancelModel => "cancel the model's run".into(),
            Action::ShowTraining => "training panel".into(),
            Action::ShowProxies => "proxy inspector".into(),
            Action::ShowLabelNext => "where to label next".into(),
            Action::NextScene => "next scan of the sequence, else next open scene".into(),
            Action::PreviousScene => {
                "previous scan of the sequence, else previous open scene".into()
            }
        }
    }
}

const fn key(key: Key) -> KeyboardShortcut {
    KeyboardShortcut::new(Modifiers::NONE, key)
}

const fn command(key: Key) -> KeyboardShortcut {
    KeyboardShortcut::new(Modifiers::COMMAND, key)
}

/// Shortcuts, most specific first: egui matches Ctrl+Z inside Ctrl+Shift+Z.
pub fn table() -> Vec<(KeyboardShortcut, Action)> {
    let shift_command = Modifiers::COMMAND.plus(Modifiers::SHIFT);
    let mut t = vec![
        (KeyboardShortcut::new(shift_command, Key::Z), Action::Redo),
        (KeyboardShortcut::new(shift_command, Key::S), Action::SaveAs),
        (
            KeyboardShortcut::new(shift_command, Key::O),
            Action::OpenFolder,
        ),
        (command(Key::Z), Action::Undo),
        (command(Key::Y), Action::Redo),
        (command(Key::O), Action::Open),
        (command(Key::S), Action::Save),
        (command(Key::R), Action::RunModel),
        (command(Key::Period), Action::CancelModel),
        (command(Key::T), Action::ShowTraining),
        (command(Key::P), Action::ShowProxies),
        (command(Key::L), Action::ShowLabelNext),
        (key(Key::F1), Action::Help),
        (key(Key::V), Action::Navigate),
        (key(Key::B), Action::Brush),
        (key(Key::L), Action::Lasso),
        (key(Key::M), Action::Grow),
        (key(Key::A), Action::AcceptPredictions),
        (key(Key::Enter), Action::ApplyPreview),
        (key(Key::Escape), Action::CancelPreview),
        (key(Key::Num1), Action::PaintPositive),
        (key(Key::Num2), Action::PaintNegative),
        (key(Key::Num3), Action::Erase),
        (key(Key::OpenBracket), Action::BrushSmaller),
        (key(Key::CloseBracket), Action::BrushBigger),
        (key(Key::Minus), Action::PointsSmaller),
        (key(Key::Equals), Action::PointsBigger),
        (key(Key::R), Action::ResetView),
        (key(Key::T), Action::TopView),
        (key(Key::Y), Action::SideView),
        (key(Key::G), Action::VisibleOnly),
        (key(Key::O), Action::Overwrite),
        (key(Key::H), Action::HeightBand),
        (key(Key::PageDown), Action::NextScene),
        (key(Key::PageUp), Action::PreviousScene),
    ];
    t.extend(ColorMode::ALL.map(|m| (key(m.key()), Action::Color(m))));
    t
}

/// The actions whose shortcuts were pressed this frame. Plain keys are left
/// alone while a text field has the keyboard.
pub fn pressed(ctx: &egui::Context) -> Vec<Action> {
    let typing = ctx.egui_wants_keyboard_input();
    let mut actions = Vec::new();
    ctx.input_mut(|i| {
        for (shortcut, action) in table() {
            if typing && shortcut.modifiers.is_none() && !matches!(shortcut.logical_key, Key::F1) {
                continue;
            }
            if i.consume_shortcut(&shortcut) {
                actions.push(action);
            }
        }
    });
    actions
}

/// A shortcut as the help window writes it: keys egui names by word
/// (`OpenBracket`) by the character they type (`[`).
pub fn shortcut_text(ctx: &egui::Context, shortcut: &KeyboardShortcut) -> String {
    let text = ctx.format_shortcut(shortcut);
    let symbol = match shortcut.logical_key {
        Key::OpenBracket => "[",
        Key::CloseBracket => "]",
        Key::Minus => "-",
        Key::Equals => "=",
        _ => return text,
    };
    match text.strip_suffix(shortcut.logical_key.name()) {
        Some(modifiers) => format!("{modifiers}{symbol}"),
        None => text,
    }
}

/// Lines of the help window that are not key presses.
const MOUSE: [(&str, &str); 8] = [
    ("Right drag", "orbit"),
    ("Left drag (navigate tool)", "orbit"),
    ("Middle drag, Shift + left drag", "pan"),
    ("Wheel", "zoom"),
    ("Ctrl + wheel", "brush radius"),
    ("Hold right button + W A S D, Q E", "fly"),
    ("Left drag (brush / lasso)", "paint"),
    ("Drop files on the window", "open them"),
];

pub fn help_ui(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Keyboard and mouse (F1)")
        .open(open)
        .resizable(true)
        .default_width(420.0)
        .show(ctx, |ui| {
            egui::ScrollArea::vertical()
                .max_height(520.0)
                .show(ui, |ui| {
                    egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                        for (shortcut, action) in table() {
                            ui.monospace(shortcut_text(ctx, &shortcut));
                            ui.label(action.describe());
                            ui.end_row();
                        }
                        for (what, does) in MOUSE {
                            ui.monospace(what);
                            ui.label(does);
                            ui.end_row();
                        }
                    });
                });
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_shortcut_is_taken_twice() {
        let t = table();
        for (i, (a, _)) in t.iter().enumerate() {
            for (b, _) in &t[i + 1..] {
                assert!(a != b, "{a:?} twice");
            }
        }
        // Every tool and colour mode has one.
        for mode in ColorMode::ALL {
            assert!(t.iter().any(|(_, act)| *act == Action::Color(mode)));
        }
    }

    #[test]
    fn help_names_keys_by_what_they_type() {
        let ctx = egui::Context::default();
        let text = |action| {
            let (shortcut, _) = table().into_iter().find(|(_, a)| *a == action).unwrap();
            shortcut_text(&ctx, &shortcut)
        };
        assert_eq!(text(Action::BrushSmaller), "[");
        assert_eq!(text(Action::BrushBigger), "]");
        assert_eq!(text(Action::PointsSmaller), "-");
        assert_eq!(text(Action::PointsBigger), "=");
        assert_eq!(text(Action::Brush), "B");
        for (shortcut, _) in table() {
            let t = shortcut_text(&ctx, &shortcut);
            assert!(!t.contains("Bracket"), "{t}");
        }
    }
}
