//! `travlab eval` as a user runs it.

use std::fs;

use serde_json::Value;
use travlab_tests::{kitti_sequence, repo_root, s, travlab_err, travlab_ok};

#[test]
fn heuristic_on_the_sample_scenes() {
    let set = repo_root().join("sample_scenes");
    let out = travlab_ok(&["eval", "--scenes", s(&set), "--heuristic", "--json"]);
    let m: Value = serde_json::from_str(&out).unwrap();
    for key in ["miou", "iou_positive", "iou_negative", "tpe"] {
        let v = m[key].as_f64().unwrap_or_else(|| panic!("{key} in {out}"));
        assert!((0.0..=1.0).contains(&v), "{key} = {v}");
    }
    assert_eq!(m["scenes"], 2);
    assert_eq!(m["points"], 160_000);
    let miou = m["miou"].as_f64().unwrap();
    let mean = 0.5 * (m["iou_positive"].as_f64().unwrap() + m["iou_negative"].as_f64().unwrap());
    assert!((miou - mean).abs() < 1e-12);
    // Better than chance, far from perfect: a floor to beat.
    assert!(miou > 0.5 && miou < 0.9, "mIoU {miou}");
    // The counts by material add up to the points.
    let classes = m["by_class_id"].as_array().unwrap();
    let points: u64 = classes
        .iter()
        .map(|c| {
            ["tp", "fp", "fn_", "tn"]
                .map(|k| c[k].as_u64().unwrap())
                .iter()
                .sum::<u64>()
        })
        .sum();
    assert_eq!(points, 160_000);
    let text = travlab_ok(&["eval", "--scenes", s(&set), "--heuristic"]);
    assert!(text.contains("mIoU") && text.contains("TPE"), "{text}");
    // Tall grass is too high for the heuristic: mostly wrong.
    let grass = text
        .lines()
        .find(|l| l.contains("tall-grass"))
        .expect(&text);
    let wrong: f64 = grass
        .split_whitespace()
        .rev()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!(wrong > 50.0, "{grass}");
}

#[test]
fn segmentation_only_sets_report_no_tpe() {
    let dir = tempfile::tempdir().unwrap();
    let scan = kitti_sequence().join("velodyne/000000.bin");
    fs::write(
        dir.path().join("scenes.toml"),
        format!("query = [\"{0}\"]\neval = [\"{0}\"]\n", scan.display()),
    )
    .unwrap();
    let m: Value = serde_json::from_str(&travlab_ok(&[
        "eval",
        "--scenes",
        s(dir.path()),
        "--heuristic",
        "--json",
    ]))
    .unwrap();
    assert!(m["tpe"].is_null(), "{m}");
    assert_eq!(
        m["points"],
        124_668 - 2_188,
        "unlabeled and outlier points are left out"
    );
    assert!(m["miou"].as_f64().unwrap() > 0.5);
}

#[test]
fn eval_needs_something_to_evaluate() {
    let e = travlab_err(&["eval", "--scenes", s(&repo_root().join("sample_scenes"))]);
    assert!(e.contains("--heuristic"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("scenes.toml"), "").unwrap();
    let e = travlab_err(&["eval", "--scenes", s(dir.path()), "--heuristic"]);
    assert!(e.contains("no eval scenes"), "{e}");
}

#[test]
fn the_bundled_model_beats_the_heuristic() {
    let set = repo_root().join("sample_scenes");
    let model = set.join("model");
    let size: u64 = ["model.safetensors", "model.json"]
        .iter()
        .map(|f| fs::metadata(model.join(f)).unwrap().len())
        .sum();
    assert!(size < 5_000_000, "the bundled model is {size} bytes");
    let eval = |what: &[&str]| -> Value {
        let mut args = vec!["eval", "--scenes", s(&set), "--json"];
        args.extend(what);
        serde_json::from_str(&travlab_ok(&args)).unwrap()
    };
    let learned = eval(&["--model", s(&model)]);
    let floor = eval(&["--heuristic"]);
    for key in ["miou", "tpe"] {
        let (a, b) = (learned[key].as_f64().unwrap(), floor[key].as_f64().unwrap());
        assert!(a > b, "{key}: model {a} vs heuristic {b}");
    }
    assert_eq!(learned["points"], floor["points"]);
}
