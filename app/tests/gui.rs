//! The app driven the way an annotator drives it, through egui_kittest:
//! pointer and key events into the real app state, no GPU.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{harness, labels, wait_for};
use eframe::egui::{Key, Modifiers, Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use travlab_app::gui::TravlabApp;
use travlab_app::gui::panels::proxy_inspector::ProxyTable;
use travlab_app::gui::view::select::{ScreenIndex, ScreenRegion};
use travlab_app::gui::workspace::document::{autosave_path, support_path};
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

fn open(h: &mut Harness<'_, TravlabApp>, path: &Path) {
    h.state_mut().open_scene(path, None);
    h.run();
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
    let projector = app.view.viewport.projector();
    let filter = app.view.tools.filter(app.view.viewport.point_size_px);
    let r = app.view.tools.radius_px;
    let dabs = ((to - from).length() / (r * 0.5)).ceil().max(1.0) as usize;
    let mut centres = vec![from];
    centres.extend((1..=dabs).map(|k| from + (to - from) * (k as f32 / dabs as f32)));
    let index = ScreenIndex::new(&doc.scene.positions_m, &projector, &filter);
    let mut all: Vec<u32> = centres
        .into_iter()
        .flat_map(|center| index.select_unsorted(&ScreenRegion::Circle { center, radius: r }, true))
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
            .sets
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

/// Runs frames until every file handed over as bytes is read (a worker
/// reads each).
fn read_files(h: &mut Harness<'_, TravlabApp>) {
    for _ in 0..1000 {
        if !h.state().jobs.decoding.is_busy() {
            h.run();
            return;
        }
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    panic!("the files were never read");
}

/// The stroke is one undo step, and Ctrl+Z brings back every label of `before`.
fn one_step_then_undo(h: &mut Harness<'_, TravlabApp>, before: &[Label]) {
    assert_eq!(
        h.state().document().unwrap().history.depth(),
        1,
        "one stroke, one undo step"
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert!(labels(h) == before, "undo restores every label");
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
    assert_eq!(h.state().workspace.len(), 1, "{:?}", h.state().messages);
    h.get_by_label("Brush (B)").click();
    h.run();
    h.key_press(Key::Num2); // paint negative
    h.run();
    let before = labels(&h);
    let centre = h.state().view.viewport.rect.center();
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
    one_step_then_undo(&mut h, &before);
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
fn a_pcd_and_a_laz_scan_are_brushed_and_their_labels_saved() {
    let dir = tempfile::tempdir().unwrap();
    let source = travlab_core::io::read_scene(&sample("support/support_000.ply")).unwrap();
    for ext in ["pcd", "laz"] {
        let path = dir.path().join(format!("scan.{ext}"));
        travlab_core::io::write_scene(&path, &source.scene).unwrap();
        let mut h = harness();
        open(&mut h, &path);
        assert_eq!(
            h.state().workspace.len(),
            1,
            "{ext}: {:?}",
            h.state().messages
        );
        // The LAZ scan's labels come back from its classification.
        assert_eq!(labels(&h), source.scene.labels, "{ext}");
        h.get_by_label("Brush (B)").click();
        h.run();
        h.key_press(Key::Num1); // paint positive
        h.run();
        let centre = h.state().view.viewport.rect.center();
        drag(&mut h, centre, centre + Vec2::new(60.0, 10.0));
        let after = labels(&h);
        assert_ne!(after, source.scene.labels, "{ext}: the stroke painted");
        h.key_press_modifiers(Modifiers::COMMAND, Key::S);
        h.run();
        let saved = support_path(&path);
        assert_eq!(saved, dir.path().join("scan.support.ply"));
        assert_eq!(
            travlab_core::io::read_scene(&saved).unwrap().scene.labels,
            after,
            "{ext}"
        );
        fs::remove_file(&saved).unwrap();
        // Dropped (or picked in a browser) as bytes, the same scene.
        let mut h = harness();
        h.state_mut()
            .open_bytes(&format!("scan.{ext}"), &fs::read(&path).unwrap());
        read_files(&mut h);
        assert_eq!(labels(&h), source.scene.labels, "{ext} from bytes");
    }
}

#[test]
fn a_semantickitti_scan_dropped_with_its_label_file_opens_labelled() {
    let mut scene = travlab_core::io::read_scene(&sample("support/support_000.ply"))
        .unwrap()
        .scene;
    // Road (40) where the sample is traversable, building (50) elsewhere.
    let ids: Vec<u16> = scene
        .labels
        .iter()
        .map(|l| if *l == Label::Positive { 40 } else { 50 })
        .collect();
    scene.class_ids = Some(ids.clone());
    let (mut scan, mut label) = (Vec::new(), Vec::new());
    travlab_core::io::kitti::write_scan(&scene, &mut scan).unwrap();
    travlab_core::io::kitti::write_labels(&ids, &mut label).unwrap();
    let mut h = harness();
    h.state_mut().open_dropped(vec![
        ("000007.label".into(), label.clone()),
        ("000007.bin".into(), scan.clone()),
    ]);
    h.run();
    read_files(&mut h);
    assert_eq!(h.state().workspace.len(), 1, "{:?}", h.state().messages);
    let got = labels(&h);
    let want: Vec<Label> = ids
        .iter()
        .map(|&id| {
            if id == 40 {
                Label::Positive
            } else {
                Label::Negative
            }
        })
        .collect();
    assert_eq!(got, want, "road positive, building negative");
    // A .label alone is refused with its name.
    let mut h = harness();
    h.state_mut()
        .open_dropped(vec![("000009.label".into(), label)]);
    h.run();
    assert_eq!(h.state().workspace.len(), 0);
    assert!(
        h.state()
            .messages
            .iter()
            .any(|m| m.error && m.text.contains("000009.label")),
        "{:?}",
        h.state().messages
    );
}

#[test]
fn a_corrupt_file_dropped_on_labelled_work_is_one_error_line_and_the_work_stays() {
    let (_dir, path) = scene_copy("support/support_000.ply");
    let mut h = harness();
    open(&mut h, &path);
    h.state_mut().document_mut().unwrap().scene.labels[0] = Label::Negative;
    let kept = labels(&h);
    let laz = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../core/src/io/testdata/laz_chunk_table_corrupt.laz");
    let noise: Vec<u8> = (0..5000u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 24) as u8)
        .collect();
    h.state_mut().open_dropped(vec![
        ("corrupt.laz".into(), fs::read(laz).unwrap()),
        ("noise.ply".into(), noise),
        (
            "short.ply".into(),
            b"ply\nformat binary_little_endian 1.0\nelement vertex 9\n".to_vec(),
        ),
    ]);
    h.run();
    read_files(&mut h);
    let app = h.state();
    assert_eq!(app.workspace.len(), 1, "{:?}", app.messages);
    assert_eq!(labels(&h), kept);
    for name in ["corrupt.laz", "noise.ply", "short.ply"] {
        let said: Vec<_> = app
            .messages
            .iter()
            .filter(|m| m.error && m.text.contains(name))
            .collect();
        assert_eq!(said.len(), 1, "{name}: {:?}", app.messages);
        assert_eq!(said[0].text.lines().count(), 1, "{}", said[0].text);
    }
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
    assert!(!h.state().view.tools.overwrite);
    let before = labels(&h);
    let c = h.state().view.viewport.rect.center();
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
    let projector = app.view.viewport.projector();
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
    let c = h.state().view.viewport.rect.center();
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
    let c = h.state().view.viewport.rect.center();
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
    let c = h.state().view.viewport.rect.center();
    drag(&mut h, c, c + Vec2::new(20.0, 20.0));
    let painted = labels(&h);
    open(&mut h, &bad);
    let app = h.state();
    assert_eq!(app.workspace.len(), 1);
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
    assert!(
        h.state().sets.scene_list.is_some(),
        "{:?}",
        h.state().messages
    );
    h.get_by_label("query/query_001.ply").click();
    h.run();
    let doc = h.state().document().expect("opened from the list");
    assert!(doc.source.ends_with("query/query_001.ply"));
    assert_eq!(doc.role, Some(travlab_core::sceneset::Role::Query));

    h.key_press(Key::B);
    h.run();
    let c = h.state().view.viewport.rect.center();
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
    assert!(h.state().panels.show_help);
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
        h.state().view.color_mode,
        travlab_app::gui::view::colors::ColorMode::Height
    );
    h.key_press(Key::F5);
    h.run();
    assert_eq!(
        h.state().view.color_mode,
        travlab_app::gui::view::colors::ColorMode::Truth
    );
    // No model has run: prediction modes are refused with a message.
    h.key_press(Key::F6);
    h.run();
    assert_eq!(
        h.state().view.color_mode,
        travlab_app::gui::view::colors::ColorMode::Truth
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
        app.view.color_mode,
        travlab_app::gui::view::colors::ColorMode::Prediction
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
        h.state().view.color_mode,
        travlab_app::gui::view::colors::ColorMode::Margin
    );
}

// ---- Training, proxies, where to label next, the grow brush ----

use std::time::{Duration, Instant};

use travlab_app::gui::view::colors::ColorMode;
use travlab_core::infer::Prediction;
use travlab_core::synth::{SynthConfig, write_set};

/// The training configuration of the small test sets: a handful of steps.
const SMALL: &str = "epochs = 2\nsteps_per_epoch = 0\npatch_points = 1024\nwarmup_epochs = 1\nlearning_rate = 0.005\nem_components = 4\nmembership_epochs = 1\nreinit_stop_epochs = 0\n[proxy]\nper_class = 8\n";

/// A synthetic set (2 query, 1 support, 1 eval scenes of `points`) with
/// `SMALL` as its train.toml, `epochs` long.
fn small_set(points: usize, epochs: usize) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let config = SynthConfig {
        seed: 3,
        points,
        query: 2,
        support: 1,
        eval: 1,
        ..Default::default()
    };
    write_set(dir.path(), &config, |_, _, _| {}).unwrap();
    let toml = SMALL.replace("epochs = 2\n", &format!("epochs = {epochs}\n"));
    fs::write(dir.path().join("train.toml"), toml).unwrap();
    dir
}

fn open_set(h: &mut Harness<'_, TravlabApp>, dir: &Path) {
    let ctx = h.ctx.clone();
    h.state_mut().open_path(dir, &ctx);
    settle(h);
    assert!(
        h.state().sets.scene_list.is_some(),
        "{:?}",
        h.state().messages
    );
}

fn run_model_and_wait(h: &mut Harness<'_, TravlabApp>) {
    h.key_press_modifiers(Modifiers::COMMAND, Key::R);
    h.run_steps(2);
    wait_for(h, 300, "the model's run", |a| !a.model_running());
    assert!(
        h.state().document().unwrap().prediction.is_some(),
        "{:?}",
        h.state().messages
    );
}

#[test]
fn train_panel_steps_plots_and_cancel_leaves_the_app_usable() {
    let set = small_set(6000, 50);
    let mut h = harness();
    open_set(&mut h, set.path());
    h.key_press_modifiers(Modifiers::COMMAND, Key::T);
    h.run();
    assert!(h.state().panels.training.open);
    // Defaults come from the set's train.toml.
    assert_eq!(h.state().panels.training.epochs, 50);
    h.get_by_label("Train").click();
    h.run_steps(2);
    assert!(h.state().training_running(), "{:?}", h.state().messages);
    wait_for(&mut h, 300, "three steps", |a| {
        a.training_run().is_some_and(|r| r.reports.len() >= 3)
    });
    let run = h.state().training_run().unwrap();
    assert_eq!(run.total_steps, 100, "50 epochs of 2 steps");
    assert!(run.reports.iter().all(|r| r.loss.is_finite()));
    assert!(
        run.progress_text().starts_with("epoch "),
        "{}",
        run.progress_text()
    );
    // The window stays responsive: frames keep coming while it trains.
    let start = Instant::now();
    h.run_steps(5);
    assert!(start.elapsed() < Duration::from_secs(5));
    h.get_by_label("Pause").click();
    h.run_steps(2);
    assert!(h.state().training_run().unwrap().paused);
    h.get_by_label("Cancel").click();
    wait_for(&mut h, 120, "the cancel", |a| !a.training_running());
    let run = h.state().training_run().unwrap();
    assert!(
        matches!(&run.ended, Some(Ok(t)) if t.contains("cancelled")),
        "{:?}",
        run.ended
    );
    assert!(run.reports.len() < 100);
    // Still usable: open a scene from the list and brush it (the panel
    // closed, so the stroke lands on the points).
    h.key_press_modifiers(Modifiers::COMMAND, Key::T);
    h.get_by_label("support/support_000.ply").click();
    h.run();
    h.key_press(Key::B);
    h.key_press(Key::Num3);
    h.run();
    let before = labels(&h);
    let c = h.state().view.viewport.rect.center();
    drag(&mut h, c, c + Vec2::new(40.0, 0.0));
    assert!(
        !changed(&before, &labels(&h)).is_empty(),
        "the stroke erased labels"
    );
}

#[test]
fn train_a_short_run_then_fine_tune_on_unsaved_labels() {
    let set = small_set(6000, 2);
    let mut h = harness();
    open_set(&mut h, set.path());
    h.get_by_label("support/support_000.ply").click();
    h.run();
    h.key_press_modifiers(Modifiers::COMMAND, Key::T);
    h.run();
    let out = PathBuf::from(&h.state().panels.training.out);
    assert!(
        out.starts_with(set.path().join("models")),
        "{}",
        out.display()
    );
    h.get_by_label("Train").click();
    h.run_steps(2);
    wait_for(&mut h, 600, "the run", |a| !a.training_running());
    let run = h.state().training_run().unwrap();
    assert!(matches!(run.ended, Some(Ok(_))), "{:?}", run.ended);
    assert_eq!(run.reports.len(), 4);
    assert!(run.after.is_some() && run.before.is_none());
    for f in [
        "model.json",
        "model.safetensors",
        "reports.jsonl",
        "checkpoint/trainer.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The CLI reads the model the app wrote.
    let eval = std::process::Command::new(env!("CARGO_BIN_EXE_travlab"))
        .args(["eval", "--json", "--scenes"])
        .arg(set.path())
        .arg("--model")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        eval.status.success(),
        "{}",
        String::from_utf8_lossy(&eval.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
    let miou = json["miou"].as_f64().unwrap();
    assert!(
        (miou - run.after.as_ref().unwrap().miou).abs() < 1e-9,
        "{json}"
    );
    // When it ends, the open scene is predicted with the new model.
    wait_for(&mut h, 300, "the prediction", |a| !a.model_running());
    assert!(h.state().document().unwrap().prediction.is_some());
    assert_eq!(h.state().view.color_mode, ColorMode::Prediction);

    // Brush the support scene, leave it unsaved, fine-tune.
    h.key_press_modifiers(Modifiers::COMMAND, Key::T);
    h.key_press(Key::F4);
    h.key_press(Key::B);
    h.key_press(Key::Num2);
    h.run();
    let c = h.state().view.viewport.rect.center();
    drag(&mut h, c, c + Vec2::new(80.0, 20.0));
    let brushed = labels(&h);
    let source = h.state().document().unwrap().source.clone();
    assert!(h.state().document().unwrap().is_dirty());
    h.key_press_modifiers(Modifiers::COMMAND, Key::T);
    h.run();
    assert_ne!(
        PathBuf::from(&h.state().panels.training.out),
        out,
        "a new folder for the next run"
    );
    let tune_out = set.path().join("models/01-finetune");
    h.get_by_label("Fine-tune").click();
    h.run_steps(2);
    assert!(
        autosave_path(&source).is_file(),
        "autosaved before training"
    );
    wait_for(&mut h, 600, "the fine-tune", |a| !a.training_running());
    let run = h.state().training_run().unwrap();
    assert!(
        run.fine_tune && matches!(run.ended, Some(Ok(_))),
        "{:?}",
        run.ended
    );
    assert!(run.before.is_some() && run.after.is_some());
    assert!(
        (run.before.as_ref().unwrap().miou - miou).abs() < 1e-9,
        "before is the trained model's figure"
    );
    assert_eq!(
        run.out.as_ref(),
        Some(&tune_out),
        "a fine-tune's own folder"
    );
    let tuned = std::fs::read_to_string(tune_out.join("model.json")).unwrap();
    assert!(tuned.contains("\"warmup_epochs\": 0"), "{tuned}");
    // No proxy re-initialised in a fine-tune.
    assert!(run.reports.iter().all(|r| r.reinitialised == 0));
    assert!(labels(&h) == brushed, "the labels on screen are untouched");
}

/// The bundled model run on a 20,000-point synthetic eval scene.
fn predicted_scene() -> (tempfile::TempDir, Harness<'static, TravlabApp>) {
    let set = small_set(20_000, 2);
    let mut h = harness();
    h.state_mut().set_model_dir(sample("model"));
    open(&mut h, &set.path().join("eval/eval_000.ply"));
    run_model_and_wait(&mut h);
    (set, h)
}

#[test]
fn proxy_inspector_counts_match_the_prediction_and_a_click_selects_its_points() {
    let (_set, mut h) = predicted_scene();
    h.key_press_modifiers(Modifiers::COMMAND, Key::P);
    h.run();
    let pred = h.state().document().unwrap().prediction.clone().unwrap();
    let mut histogram = vec![0u64; 256];
    for &p in &pred.proxy {
        histogram[p as usize] += 1;
    }
    let ProxyTable { rows, health, .. } = h
        .state()
        .panels
        .proxies
        .table
        .clone()
        .expect("rows for the prediction");
    assert_eq!(rows.len(), 256);
    for r in &rows {
        assert_eq!(r.members, histogram[r.id], "proxy {}", r.id);
        assert_eq!(r.empty(), histogram[r.id] == 0);
    }
    let occupied = histogram[..128].iter().filter(|&&c| c > 0).count();
    assert_eq!(health.positive.occupied, Some(occupied));
    // Sorting by points: a click on the header, then another for descending.
    h.get_by_label("points").click();
    h.run();
    h.get_by_label("points (asc)").click();
    h.run();
    let sorted = h.state().panels.proxies.sorted();
    assert!(sorted.windows(2).all(|w| w[0].members >= w[1].members));
    let busiest = sorted[0].id;
    h.get_by_label(&format!("proxy {busiest}")).click();
    h.run();
    let camera = h.state().view.viewport.camera;
    let want: Vec<u32> = (0..pred.proxy.len() as u32)
        .filter(|&i| pred.proxy[i as usize] == busiest as i32)
        .collect();
    let got = h
        .state()
        .highlighted()
        .expect("a highlight")
        .indices
        .clone();
    assert_eq!(got, want, "exactly its points");
    h.get_by_label("Clear highlight").click();
    h.run();
    assert!(h.state().highlighted().is_none());
    assert_eq!(
        h.state().view.viewport.camera,
        camera,
        "clearing keeps the view"
    );
}

#[test]
fn label_next_regions_are_ordered_by_margin_and_show_the_change() {
    let (_set, mut h) = predicted_scene();
    h.key_press_modifiers(Modifiers::COMMAND, Key::L);
    h.run();
    let lists = h
        .state()
        .panels
        .label_next
        .lists
        .clone()
        .expect("lists for the prediction");
    assert!(lists.unsure.len() >= 5, "{}", lists.unsure.len());
    let margins: Vec<f32> = lists
        .unsure
        .iter()
        .map(|e| e.region.mean_abs_margin)
        .collect();
    assert!(margins.windows(2).all(|w| w[0] <= w[1]), "{margins:?}");
    let shares: Vec<f32> = lists
        .disagree
        .iter()
        .map(|e| e.region.disagree_share)
        .collect();
    assert!(shares.windows(2).all(|w| w[0] >= w[1]), "{shares:?}");
    // The least sure region is less sure than the scene as a whole.
    let pred = h.state().document().unwrap().prediction.clone().unwrap();
    let mean = pred.margin.iter().map(|m| m.abs()).sum::<f32>() / pred.margin.len() as f32;
    assert!(margins[0] < mean, "{} vs {mean}", margins[0]);
    let camera = h.state().view.viewport.camera;
    h.get_by_label("unsure 1").click();
    h.run();
    assert_eq!(
        h.state().highlighted().unwrap().indices,
        lists.unsure[0].region.indices
    );
    assert_ne!(h.state().view.viewport.camera, camera, "framed");
    h.get_by_label("Colour by doubt (F11)").click();
    h.run();
    assert_eq!(h.state().view.color_mode, ColorMode::LabelNext);
    // A new prediction: each region shows its margin under it.
    run_model_and_wait(&mut h);
    let after = h.state().panels.label_next.lists.clone().unwrap();
    for e in &after.unsure {
        let a = e.after.expect("the new margin");
        assert!(
            (a - e.region.mean_abs_margin).abs() < 1e-4,
            "the same model again"
        );
    }
}

/// A 60 x 60 plane at 0.1 m whose 20 x 20 block in the middle embeds
/// differently from the rest, and a twin block across a gap that embeds
/// like it.
fn planted_plane(dir: &Path) -> (PathBuf, Vec<bool>, Prediction) {
    let (mut pts, mut emb, mut planted) = (Vec::new(), Vec::new(), Vec::new());
    for iy in 0..60 {
        for ix in 0..60 {
            pts.push([ix as f32 * 0.1, iy as f32 * 0.1, 0.0]);
            let block = (20..40).contains(&ix) && (20..40).contains(&iy);
            let twin = (50..58).contains(&ix) && (50..58).contains(&iy);
            let mut e = vec![0i8; 32];
            if block || twin {
                e[0] = 120;
                e[1] = 30;
            } else {
                e[1] = 127;
            }
            emb.extend(e);
            planted.push(block);
        }
    }
    let n = pts.len();
    let scene = travlab_core::Scene::from_positions(pts);
    let path = dir.join("plane.ply");
    travlab_core::io::write_scene(&path, &scene).unwrap();
    let pred = Prediction {
        positive: vec![true; n],
        traversability: vec![0.5; n],
        masked: vec![0.5; n],
        margin: vec![1.0; n],
        proxy: vec![0; n],
        embedding: emb,
        embedding_dim: 32,
        ..Default::default()
    };
    (path, planted, pred)
}

#[test]
fn grow_takes_the_planted_cluster_stops_at_its_edge_and_undo_restores() {
    let dir = tempfile::tempdir().unwrap();
    let (path, planted, pred) = planted_plane(dir.path());
    let mut h = harness();
    open(&mut h, &path);
    {
        let app = h.state_mut();
        let doc = app.document_mut().unwrap();
        doc.prediction = Some(pred);
        doc.prediction_rev += 1;
        app.view.tools.radius_px = 4.0;
    }
    h.key_press(Key::M);
    h.key_press(Key::Num2);
    h.run();
    let before = labels(&h);
    // The block's middle on screen.
    let projector = h.state().view.viewport.projector();
    let (at, _) = projector.project([2.95, 2.95, 0.0]).unwrap();
    drag(&mut h, at, at + Vec2::new(2.0, 0.0));
    let preview = h.state().view.grow.preview.clone().expect("a preview");
    let want: Vec<u32> = (0..planted.len() as u32)
        .filter(|&i| planted[i as usize])
        .collect();
    assert_eq!(
        preview.indices, want,
        "the block, not the rest nor its twin"
    );
    assert!(labels(&h) == before, "a preview paints nothing");
    assert_eq!(h.state().highlighted().unwrap().indices, want);
    // A lower threshold than the two embeddings' cosine takes the plane too.
    h.state_mut().view.grow.min_cosine = 0.2;
    h.state_mut().regrow();
    assert_eq!(
        h.state().view.grow.preview.as_ref().unwrap().indices.len(),
        3600
    );
    h.state_mut().view.grow.min_cosine = 0.9;
    h.state_mut().regrow();
    h.key_press(Key::Enter);
    h.run();
    let after = labels(&h);
    for (i, (&l, &p)) in after.iter().zip(&planted).enumerate() {
        let expect = if p { Label::Negative } else { before[i] };
        assert_eq!(l, expect, "point {i}");
    }
    one_step_then_undo(&mut h, &before);
}

#[test]
fn the_model_run_shows_progress_and_cancels() {
    let (_dir, path) = scene_copy("eval/eval_000.ply");
    let mut h = harness();
    h.state_mut().set_model_dir(sample("model"));
    open(&mut h, &path);
    h.key_press_modifiers(Modifiers::COMMAND, Key::R);
    h.step();
    assert!(
        h.state().model_progress().is_some(),
        "a progress while it runs"
    );
    h.key_press_modifiers(Modifiers::COMMAND, Key::Period);
    h.step();
    wait_for(&mut h, 300, "the cancel", |a| !a.model_running());
    assert!(h.state().document().unwrap().prediction.is_none());
    assert!(
        h.state()
            .messages
            .last()
            .unwrap()
            .text
            .contains("cancelled"),
        "{:?}",
        h.state().messages
    );
    // The app goes on: the next run completes.
    run_model_and_wait(&mut h);
}

#[test]
fn label_next_lists_go_when_a_scene_before_theirs_closes() {
    let dir = tempfile::tempdir().unwrap();
    let (path, _, pred) = planted_plane(dir.path());
    let (_a, first) = scene_copy("query/query_000.ply");
    let (_c, last) = scene_copy("query/query_001.ply");
    let mut h = harness();
    open(&mut h, &first);
    open(&mut h, &path);
    {
        let doc = h.state_mut().document_mut().unwrap();
        doc.prediction = Some(pred);
        doc.prediction_rev += 1;
    }
    h.key_press_modifiers(Modifiers::COMMAND, Key::L);
    h.run();
    let lists = h
        .state()
        .panels
        .label_next
        .lists
        .clone()
        .expect("the plane's regions");
    let plane = h.state().workspace.id_at(1).unwrap();
    assert_eq!(lists.doc, plane);
    // The window closed, the lists stay as they were.
    h.state_mut().panels.label_next.open = false;
    open(&mut h, &last);
    assert_eq!(
        h.state().panels.label_next.lists.as_ref().map(|l| l.doc),
        Some(plane)
    );
    // The plane moves from index 1 to 0 and the last scene (no prediction)
    // takes index 1: the plane's regions must not pass for its.
    let first = h.state().workspace.id_at(0).unwrap();
    h.state_mut().close(first);
    h.state_mut().panels.label_next.open = true;
    h.run();
    assert_eq!(h.state().workspace.active_index(), Some(1));
    assert!(
        h.state().panels.label_next.lists.is_none(),
        "no regions without a prediction"
    );
}
