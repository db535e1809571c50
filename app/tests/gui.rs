//! The app driven the way an annotator drives it, through egui_kittest:
//! pointer and key events into the real app state, no GPU.

use std::fs;
use std::path::{Path, PathBuf};

use eframe::egui::{Key, Modifiers, Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use travlab_app::gui::TravlabApp;
use travlab_app::gui::document::{autosave_path, support_path};
use travlab_app::gui::select::{Region, ScreenIndex};
use travlab_core::scene::Label;

fn sample(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../sample_scenes")
        .join(rel)
}

/// A copy of a sample scene in a fresh folder, so saves land there.
fn scene_copy(rel: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(Path::new(rel).file_name().unwrap());
    fs::copy(sample(rel), &path).unwrap();
    (dir, path)
}

fn harness<'a>() -> Harness<'a, TravlabApp> {
    Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .build_ui_state(
            |ui, app: &mut TravlabApp| app.ui(ui),
            TravlabApp::new(false),
        )
}

fn open(h: &mut Harness<'_, TravlabApp>, path: &Path) {
    h.state_mut().open_scene(path, None);
    h.run();
}

fn labels(h: &Harness<'_, TravlabApp>) -> Vec<Label> {
    h.state().document().unwrap().scene.labels.clone()
}

/// A press at `from`, a move to `to`, a release: one stroke.
fn drag(h: &mut Harness<'_, TravlabApp>, from: Pos2, to: Pos2) {
    h.hover_at(from);
    h.run();
    h.drag_at(from);
    h.run();
    h.hover_at(to);
    h.run();
    h.drop_at(to);
    h.run();
}

/// The points the brush dabs from `from` to `to` cover, as the app sees them.
fn under_stroke(h: &Harness<'_, TravlabApp>, from: Pos2, to: Pos2) -> Vec<u32> {
    let app = h.state();
    let doc = app.document().unwrap();
    let projector = app.viewport.projector();
    let filter = app.tools.filter(app.viewport.point_size_px);
    let r = app.tools.radius_px;
    let dabs = ((to - from).length() / (r * 0.5)).ceil().max(1.0) as usize;
    let mut centres = vec![from];
    centres.extend((1..=dabs).map(|k| from + (to - from) * (k as f32 / dabs as f32)));
    let index = ScreenIndex::new(&doc.scene.positions_m, &projector, &filter);
    let mut all: Vec<u32> = centres
        .into_iter()
        .flat_map(|center| index.select_unsorted(&Region::Circle { center, radius: r }, true))
        .collect();
    all.sort_unstable();
    all.dedup();
    all
}

/// Runs frames until the scene list's background label counts are all in
/// (each arrives with a repaint).
fn settle(h: &mut Harness<'_, TravlabApp>) {
    for _ in 0..1000 {
        let loading = h
            .state()
            .scene_list
            .as_ref()
            .is_some_and(|l| l.is_loading());
        if h.try_run().is_ok() && !loading {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    panic!("the app kept repainting");
}

fn changed(a: &[Label], b: &[Label]) -> Vec<u32> {
    (0..a.len() as u32)
        .filter(|&i| a[i as usize] != b[i as usize])
        .collect()
}

#[test]
fn brush_undo_redo_save_and_reopen() {
    let (_dir, path) = scene_copy("query/query_000.ply");
    let mut h = harness();
    open(&mut h, &path);
    assert_eq!(h.state().docs.len(), 1, "{:?}", h.state().messages);
    h.get_by_label("Brush (B)").click();
    h.run();
    h.key_press(Key::Num2); // paint negative
    h.run();
    let before = labels(&h);
    let centre = h.state().viewport.rect.center();
    let (from, to) = (centre, centre + Vec2::new(60.0, 10.0));
    let expected: Vec<u32> = under_stroke(&h, from, to)
        .into_iter()
        .filter(|&i| before[i as usize] != Label::Negative)
        .collect();
    assert!(
        expected.len() > 20,
        "the stroke should cover points: {}",
        expected.len()
    );
    drag(&mut h, from, to);
    let after = labels(&h);
    assert_eq!(
        changed(&before, &after),
        expected,
        "the stroke changed other points"
    );
    assert!(
        expected
            .iter()
            .all(|&i| after[i as usize] == Label::Negative)
    );
    assert!(h.state().document().unwrap().is_dirty());
    assert_eq!(
        h.state().document().unwrap().history.depth(),
        1,
        "one stroke, one undo step"
    );

    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert_eq!(labels(&h), before, "undo restores every label");
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.run();
    assert_eq!(labels(&h), after, "redo repaints the stroke");

    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run();
    let saved = support_path(&path);
    assert!(saved.is_file(), "{:?}", h.state().messages);
    assert!(!h.state().document().unwrap().is_dirty());
    // The source scan is untouched.
    assert_eq!(
        fs::read(&path).unwrap(),
        fs::read(sample("query/query_000.ply")).unwrap()
    );

    // Close and reopen: exactly the saved labels, point by point.
    drop(h);
    let mut h = harness();
    open(&mut h, &path);
    assert_eq!(labels(&h), after);
    let mut h2 = harness();
    open(&mut h2, &saved);
    assert_eq!(labels(&h2), after);
    assert_eq!(
        travlab_core::io::read_scene(&saved).unwrap().scene.labels,
        after
    );
}

#[test]
fn lasso_paints_what_it_encloses_and_overwrite_off_keeps_labels() {
    let (_dir, path) = scene_copy("support/support_000.ply");
    let mut h = harness();
    open(&mut h, &path);
    h.key_press(Key::L);
    h.key_press(Key::Num1);
    h.key_press(Key::O); // overwrite off
    h.run();
    assert!(!h.state().tools.overwrite);
    let before = labels(&h);
    let c = h.state().viewport.rect.center();
    let corners = [(-80.0, -60.0), (90.0, -50.0), (70.0, 80.0), (-60.0, 70.0)]
        .map(|(x, y)| c + Vec2::new(x, y));
    h.hover_at(corners[0]);
    h.run();
    h.drag_at(corners[0]);
    h.run();
    for p in &corners[1..] {
        h.hover_at(*p);
        h.run();
    }
    h.drop_at(corners[3]);
    h.run();
    let after = labels(&h);
    let changed = changed(&before, &after);
    assert!(!changed.is_empty());
    let app = h.state();
    let doc = app.document().unwrap();
    let projector = app.viewport.projector();
    for &i in &changed {
        assert_eq!(
            before[i as usize],
            Label::Unlabeled,
            "overwrite off took a labelled point"
        );
        assert_eq!(after[i as usize], Label::Positive);
        let (s, _) = projector
            .project(doc.scene.positions_m[i as usize])
            .unwrap();
        assert!(
            s.x > c.x - 81.0 && s.x < c.x + 91.0 && s.y > c.y - 61.0 && s.y < c.y + 81.0,
            "point {i} at {s:?} is outside the lasso"
        );
    }
}

#[test]
fn a_failing_save_keeps_the_labels_and_says_why() {
    let (dir, path) = scene_copy("query/query_000.ply");
    let mut h = harness();
    open(&mut h, &path);
    h.key_press(Key::B);
    h.run();
    let c = h.state().viewport.rect.center();
    drag(&mut h, c, c + Vec2::new(30.0, 0.0));
    let painted = labels(&h);
    assert!(h.state().document().unwrap().is_dirty());

    use std::os::unix::fs::PermissionsExt;
    fs::set_permissions(dir.path(), fs::Permissions::from_mode(0o555)).unwrap();
    // Root ignores permissions: then a folder where the file would go fails the save.
    let probe = dir.path().join("probe");
    if fs::write(&probe, b"x").is_ok() {
        fs::remove_file(&probe).unwrap();
        fs::create_dir(support_path(&path)).unwrap();
    }
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run();
    fs::set_permissions(dir.path(), fs::Permissions::from_mode(0o755)).unwrap();
    let app = h.state();
    let last = app.messages.last().expect("a message");
    assert!(last.error && last.text.contains("not saved"), "{last:?}");
    assert_eq!(labels(&h), painted, "the labels are still there");
    assert!(h.state().document().unwrap().is_dirty(), "still unsaved");
}

#[test]
fn autosave_after_a_minute_and_recovery_on_open() {
    let (_dir, path) = scene_copy("query/query_000.ply");
    let mut h = Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .with_step_dt(5.0)
        .build_ui_state(
            |ui, app: &mut TravlabApp| app.ui(ui),
            TravlabApp::new(false),
        );
    open(&mut h, &path);
    h.key_press(Key::B);
    h.run();
    let c = h.state().viewport.rect.center();
    drag(&mut h, c, c + Vec2::new(0.0, 40.0));
    let painted = labels(&h);
    let autosave = autosave_path(&path);
    assert!(!autosave.exists(), "no autosave before a minute passed");
    h.run_steps(14); // 70 s at 5 s a frame
    assert!(autosave.is_file(), "autosaved: {:?}", h.state().messages);
    assert!(!support_path(&path).exists(), "an autosave is not a save");
    drop(h); // a crash: nothing saved

    let mut h = harness();
    open(&mut h, &path);
    assert_eq!(h.state().pending_recovery(), Some(autosave.as_path()));
    assert_ne!(labels(&h), painted);
    h.get_by_label("Recover").click();
    h.run();
    assert_eq!(labels(&h), painted, "recovered point by point");
    assert!(h.state().document().unwrap().is_dirty());
    // Saving supersedes the autosave.
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run();
    assert!(!autosave.exists());
    let mut h = harness();
    open(&mut h, &path);
    assert_eq!(h.state().pending_recovery(), None);
    assert_eq!(labels(&h), painted);
}

#[test]
fn a_bad_file_shows_an_error_and_loses_nothing() {
    let (dir, path) = scene_copy("query/query_000.ply");
    let bad = dir.path().join("broken.ply");
    fs::write(&bad, b"ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nend_header\n\x01\x02").unwrap();
    let mut h = harness();
    open(&mut h, &path);
    h.key_press(Key::B);
    h.run();
    let c = h.state().viewport.rect.center();
    drag(&mut h, c, c + Vec2::new(20.0, 20.0));
    let painted = labels(&h);
    open(&mut h, &bad);
    let app = h.state();
    assert_eq!(app.docs.len(), 1);
    let last = app.messages.last().unwrap();
    assert!(last.error && last.text.contains("broken.ply"), "{last:?}");
    assert_eq!(labels(&h), painted);
    assert!(h.state().document().unwrap().is_dirty());
    // The error is on screen (in the status bar and the message list).
    assert!(h.query_all_by_label_contains("broken.ply").count() >= 1);
}

#[test]
fn the_scene_set_lists_scenes_and_takes_saved_labels() {
    let dir = tempfile::tempdir().unwrap();
    for sub in ["query", "support", "eval"] {
        fs::create_dir_all(dir.path().join(sub)).unwrap();
        for entry in fs::read_dir(sample(sub)).unwrap() {
            let p = entry.unwrap().path();
            if p.extension().is_some_and(|e| e == "ply")
                && !p.to_string_lossy().contains(".support.")
            {
                fs::copy(&p, dir.path().join(sub).join(p.file_name().unwrap())).unwrap();
            }
        }
    }
    fs::write(
        dir.path().join("scenes.toml"),
        "query = [\"query/*.ply\"]\nsupport = [\"support/support_000.ply\"]\neval = [\"eval/*.ply\"]\n",
    )
    .unwrap();
    let mut h = harness();
    let ctx = h.ctx.clone();
    h.state_mut().open_path(dir.path(), &ctx);
    settle(&mut h);
    assert!(h.state().scene_list.is_some(), "{:?}", h.state().messages);
    h.get_by_label("query/query_001.ply").click();
    h.run();
    let doc = h.state().document().expect("opened from the list");
    assert!(doc.source.ends_with("query/query_001.ply"));
    assert_eq!(doc.role, Some(travlab_core::sceneset::Role::Query));

    h.key_press(Key::B);
    h.run();
    let c = h.state().viewport.rect.center();
    drag(&mut h, c, c + Vec2::new(30.0, 0.0));
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run();
    h.get_by_label("Add saved labels to the scene set").click();
    settle(&mut h);
    let set = travlab_core::sceneset::SceneSet::open(dir.path()).unwrap();
    assert!(
        set.support
            .iter()
            .any(|p| p.ends_with("query/query_001.support.ply")),
        "{:?} {:?}",
        set.support,
        h.state().messages
    );
    // The saved labels are a support scene, not one more query scene.
    assert!(
        !set.query
            .iter()
            .any(|p| p.to_string_lossy().contains(".support."))
    );
}

#[test]
fn f1_opens_the_help_with_every_shortcut() {
    let mut h = harness();
    h.run();
    h.key_press(Key::F1);
    h.run();
    assert!(h.state().show_help);
    h.get_by_label("Keyboard and mouse (F1)");
    h.get_by_label("colour by margin");
    h.get_by_label("undo the last stroke");
}

#[test]
fn colour_modes_switch_by_key_when_the_scene_has_them() {
    let (_dir, path) = scene_copy("eval/eval_000.ply");
    let mut h = harness();
    open(&mut h, &path);
    h.key_press(Key::F2);
    h.run();
    assert_eq!(
        h.state().color_mode,
        travlab_app::gui::colors::ColorMode::Height
    );
    h.key_press(Key::F5);
    h.run();
    assert_eq!(
        h.state().color_mode,
        travlab_app::gui::colors::ColorMode::Truth
    );
    // No model has run: prediction modes are refused with a message.
    h.key_press(Key::F6);
    h.run();
    assert_eq!(
        h.state().color_mode,
        travlab_app::gui::colors::ColorMode::Truth
    );
    assert!(
        h.state()
            .messages
            .last()
            .unwrap()
            .text
            .contains("run a model")
    );
}

#[test]
fn the_bundled_model_runs_on_an_open_scene() {
    let (_dir, path) = scene_copy("eval/eval_000.ply");
    let mut h = harness();
    h.state_mut().set_model_dir(sample("model"));
    open(&mut h, &path);
    h.key_press_modifiers(Modifiers::COMMAND, Key::R);
    h.run_steps(2);
    assert!(h.state().model_running(), "{:?}", h.state().messages);
    let start = std::time::Instant::now();
    while h.state().model_running() && start.elapsed().as_secs() < 300 {
        std::thread::sleep(std::time::Duration::from_millis(100));
        h.step();
    }
    let app = h.state();
    let doc = app.document().unwrap();
    let p = doc
        .prediction
        .as_ref()
        .unwrap_or_else(|| panic!("{:?}", app.messages));
    assert_eq!(p.positive.len(), doc.scene.len(), "every point predicted");
    assert_eq!(
        app.color_mode,
        travlab_app::gui::colors::ColorMode::Prediction
    );
    // The prediction agrees with the eval scene's truth on most points.
    let agree = doc
        .scene
        .labels
        .iter()
        .zip(&p.positive)
        .filter(|(l, s)| **l != Label::Unlabeled && (**l == Label::Positive) == **s)
        .count();
    let labelled = doc
        .scene
        .labels
        .iter()
        .filter(|l| **l != Label::Unlabeled)
        .count();
    assert!(agree * 10 > labelled * 8, "{agree} of {labelled}");
    for key in [Key::F7, Key::F8, Key::F9, Key::F10] {
        h.key_press(key);
        h.run();
    }
    assert_eq!(
        h.state().color_mode,
        travlab_app::gui::colors::ColorMode::Margin
    );
}
