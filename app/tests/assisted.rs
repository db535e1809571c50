//! Labelling with the model's help, driven as an annotator drives it
//! (egui_kittest): accepting the model's confident predictions.

mod common;

use std::path::{Path, PathBuf};

use common::{harness, labels, wait_for};
use eframe::egui::{Key, Modifiers};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use travlab_app::gui::TravlabApp;
use travlab_core::infer::Prediction;
use travlab_core::scene::Label;

/// A 30 x 30 plane whose margins step through -0.3 .. 0.3, point 0
/// labelled negative though its margin says traversable.
fn predicted_plane(dir: &Path) -> (PathBuf, Prediction) {
    let pts: Vec<[f32; 3]> = (0..900)
        .map(|i| [(i % 30) as f32 * 0.1, (i / 30) as f32 * 0.1, 0.0])
        .collect();
    let n = pts.len();
    let mut scene = travlab_core::Scene::from_positions(pts);
    scene.labels[0] = Label::Negative;
    let path = dir.join("plane.ply");
    travlab_core::io::write_scene(&path, &scene).unwrap();
    let mut margin: Vec<f32> = (0..n).map(|i| ((i % 7) as f32 - 3.0) * 0.1).collect();
    margin[0] = 0.3;
    margin[1] = f32::NAN;
    let pred = Prediction {
        positive: margin.iter().map(|&m| m > 0.0).collect(),
        traversability: vec![0.5; n],
        masked: vec![0.5; n],
        margin,
        proxy: vec![0; n],
        ..Default::default()
    };
    (path, pred)
}

#[test]
fn accepting_predictions_takes_exactly_the_sure_points_in_one_undo_step() {
    let dir = tempfile::tempdir().unwrap();
    let (path, pred) = predicted_plane(dir.path());
    let margin = pred.margin.clone();
    let mut h = harness();
    h.state_mut().open_scene(&path, None);
    h.run();
    {
        let doc = h.state_mut().document_mut().unwrap();
        doc.prediction = Some(pred);
        doc.prediction_rev += 1;
    }
    h.run();
    let before = labels(&h);
    assert_eq!(before[0], Label::Negative);
    h.state_mut().set_accept(0.15, false);
    h.key_press(Key::A);
    h.run();
    let sure = |i: usize| margin[i].abs() > 0.15;
    let preview = h.state().view.accept.preview.clone().expect("a preview");
    let want_pos: Vec<u32> = (1..900u32)
        .filter(|&i| sure(i as usize) && margin[i as usize] > 0.0)
        .collect();
    let want_neg: Vec<u32> = (1..900u32)
        .filter(|&i| sure(i as usize) && margin[i as usize] < 0.0)
        .collect();
    assert_eq!(
        preview.confident.positive, want_pos,
        "labelled point 0 kept"
    );
    assert_eq!(preview.confident.negative, want_neg);
    assert!(labels(&h) == before, "a preview writes nothing");
    assert_eq!(
        h.state().highlighted().unwrap().indices.len(),
        want_pos.len() + want_neg.len()
    );
    // The slider's threshold, moved, changes the preview live.
    h.state_mut().set_accept(0.25, false);
    h.run();
    let fewer = h
        .state()
        .view
        .accept
        .preview
        .as_ref()
        .unwrap()
        .confident
        .len();
    assert_eq!(fewer, (1..900).filter(|&i| margin[i].abs() > 0.25).count());
    h.state_mut().set_accept(0.15, false);
    h.run();
    h.get_by_label("Accept (Enter)").click();
    h.run();
    let after = labels(&h);
    for i in 0..900 {
        let expect = match () {
            _ if i == 0 || !sure(i) => before[i],
            _ if margin[i] > 0.0 => Label::Positive,
            _ => Label::Negative,
        };
        assert_eq!(after[i], expect, "point {i} (margin {})", margin[i]);
    }
    assert_eq!(h.state().document().unwrap().history.depth(), 1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run();
    assert!(labels(&h) == before, "one undo takes it all back");
    // With overwrite ticked, the labelled point takes the prediction too.
    h.get_by_label("Overwrite labelled points").click();
    h.run();
    assert!(h.state().view.accept.overwrite);
    h.key_press(Key::A);
    h.run();
    let preview = h.state().view.accept.preview.clone().unwrap();
    assert_eq!(preview.confident.positive[0], 0);
    h.key_press(Key::Escape);
    h.run();
    assert!(h.state().view.accept.preview.is_none());
    assert!(labels(&h) == before, "cancel writes nothing");
}

// ---- Sequences ----

fn sample_model() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../sample_scenes/model")
}

/// Three unlabelled synthetic scans, named out of their order.
fn scan_folder(dir: &Path) -> Vec<PathBuf> {
    let limits = travlab_core::synth::RobotLimits::default();
    ["b.ply", "a.ply", "c.ply"]
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let mut scene = travlab_core::synth::synth_scene(
                i as u64 + 3,
                6000,
                travlab_core::sceneset::Role::Eval,
                &limits,
            );
            scene.labels.iter_mut().for_each(|l| *l = Label::Unlabeled);
            let path = dir.join(name);
            travlab_core::io::write_scene(&path, &scene).unwrap();
            path
        })
        .collect()
}

fn open_name(h: &Harness<'_, TravlabApp>) -> String {
    let doc = h
        .state()
        .document()
        .unwrap_or_else(|| panic!("no scene open: {:?}", h.state().messages));
    doc.source
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned()
}

#[test]
fn a_sequence_opens_in_order_and_its_suggestions_wait_for_acceptance() {
    let dir = tempfile::tempdir().unwrap();
    scan_folder(dir.path());
    let mut h = harness();
    h.state_mut().set_model_dir(sample_model());
    let ctx = h.ctx.clone();
    h.state_mut().open_path(dir.path(), &ctx);
    h.run();
    assert_eq!(open_name(&h), "a.ply", "{:?}", h.state().messages);
    assert_eq!(
        h.state()
            .workspace
            .sequence
            .as_ref()
            .unwrap()
            .position_text(),
        "scan 1 of 3: a.ply"
    );
    // A stroke on the first scan, then the next scan.
    {
        let doc = h.state_mut().document_mut().unwrap();
        let mut stroke = travlab_app::gui::workspace::history::Stroke::default();
        stroke.paint(&mut doc.scene.labels, &[0, 1, 2], Label::Positive, |_| true);
        doc.commit(stroke);
    }
    h.key_press(Key::PageDown);
    h.run();
    assert!(
        dir.path().join("a.support.ply").is_file(),
        "the first scan's labels saved on moving on"
    );
    assert_eq!(open_name(&h), "b.ply");
    assert_eq!(h.state().workspace.len(), 1, "one scan open at a time");
    wait_for(&mut h, 300, "the model on the next scan", |a| {
        !a.model_running() && a.document().is_some_and(|d| d.prediction.is_some())
    });
    let preview = h.state().view.accept.preview.clone().expect("suggestions");
    assert!(!preview.confident.is_empty());
    assert!(
        labels(&h).iter().all(|&l| l == Label::Unlabeled),
        "suggestions are not written before acceptance"
    );
    h.key_press(Key::Enter);
    h.run();
    let accepted = labels(&h);
    assert_eq!(
        accepted.iter().filter(|&&l| l != Label::Unlabeled).count(),
        preview.confident.len()
    );
    // Back: the first scan's labels as saved; the second's saved too.
    // Each scan opened runs the model for its suggestions: the frames go
    // on until it is done.
    h.key_press(Key::PageUp);
    h.step();
    wait_for(&mut h, 300, "the first scan again", |a| !a.model_running());
    assert_eq!(open_name(&h), "a.ply");
    assert_eq!(&labels(&h)[..3], &[Label::Positive; 3]);
    assert!(dir.path().join("b.support.ply").is_file());
    h.key_press(Key::PageUp);
    h.step();
    wait_for(&mut h, 300, "no scan before the first", |a| {
        !a.model_running()
    });
    assert_eq!(open_name(&h), "a.ply", "no scan before the first");
}

// ---- Folders known by their files (a browser's) ----

/// Every file under `dir`, as a browser's folder lists them.
fn listing(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p);
            }
        }
    }
    out
}

#[test]
fn a_listed_scene_set_is_counted_and_trains_on_its_scenes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sample_scenes");
    let files = listing(&root);
    let texts: Vec<(PathBuf, String)> = ["scenes.toml", "train.toml"]
        .iter()
        .map(|n| (root.join(n), std::fs::read_to_string(root.join(n)).unwrap()))
        .collect();
    let mut h = harness();
    h.state_mut().open_folder(&root, &files, &texts);
    wait_for(&mut h, 100, "the set's scenes read", |a| {
        a.sets
            .scene_list
            .as_ref()
            .is_some_and(|l| l.counted() == 10)
    });
    let app = h.state();
    assert!(app.messages.iter().all(|m| !m.error), "{:?}", app.messages);
    assert_eq!(app.panels.training.page_query.len(), 6);
    assert_eq!(app.panels.training.page_support.len(), 2);
    assert!(
        app.panels
            .training
            .page_query
            .iter()
            .all(|(_, s)| !s.labels.contains(&Label::Negative)),
        "query scenes are labelled as query scenes: positives or nothing"
    );
    assert!(
        app.panels.training.base_from.ends_with("train.toml"),
        "{}",
        app.panels.training.base_from
    );
    assert_eq!(
        app.workspace.len(),
        0,
        "listing a set opens none of its scenes"
    );
}

#[test]
fn a_listed_folder_of_scans_is_a_sequence_and_a_bad_one_says_why() {
    let dir = tempfile::tempdir().unwrap();
    scan_folder(dir.path());
    let mut h = harness();
    let files = listing(dir.path());
    h.state_mut().open_folder(dir.path(), &files, &[]);
    h.run();
    assert_eq!(open_name(&h), "a.ply", "{:?}", h.state().messages);
    let empty = tempfile::tempdir().unwrap();
    let notes = empty.path().join("notes.txt");
    std::fs::write(&notes, "x").unwrap();
    h.state_mut().open_folder(empty.path(), &[notes], &[]);
    h.run();
    let said = &h.state().messages.last().unwrap();
    assert!(
        said.error && said.text.contains("no scans in this folder"),
        "{}",
        said.text
    );
}
