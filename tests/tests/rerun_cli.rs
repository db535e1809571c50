//! `travlab infer --rrd` and `travlab train --rrd` recordings, read back by
//! the Rerun SDK of the same version (`tests/install_rerun.sh`), hold the
//! entities, point counts, class ids and values of the run; bad sinks are
//! one clear line.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;
use travlab_tests::{
    ply_column, repo_root, rrd_dump, s, synth_small_set, train_args, travlab, travlab_err,
    travlab_ok,
};

const SMALL: &str = "steps_per_epoch = 0\npatch_points = 1024\nwarmup_epochs = 1\nlearning_rate = 0.005\nem_components = 4\nmembership_epochs = 1\nreinit_stop_epochs = 0\n[proxy]\nper_class = 8\n";

/// A small synthetic set and a short config in `dir`.
fn small(dir: &Path, seed: u64, points: usize) -> (PathBuf, PathBuf) {
    let set = dir.join("set");
    synth_small_set(&set, seed, points);
    let config = dir.join("small.toml");
    fs::write(&config, SMALL).unwrap();
    (set, config)
}

/// `travlab train` of `set` into `model` for `epochs`, with the sink flags.
fn train(
    set: &Path,
    model: &Path,
    config: &Path,
    epochs: &str,
    sinks: &[&str],
) -> std::process::Output {
    let mut args = train_args(set, model, config, &["--epochs", epochs]);
    args.extend(sinks);
    travlab(&args)
}

/// A recording opens in our layout.
fn assert_has_blueprint(dump: &Value) {
    assert!(
        !dump["blueprints"].as_array().unwrap().is_empty(),
        "a blueprint"
    );
}

/// The chunks of `entity` in the recording.
fn chunks<'a>(dump: &'a Value, entity: &str) -> Vec<&'a Value> {
    dump["recordings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["entity"] == entity)
        .collect()
}

/// Every row of `component` of `entity`, with its time on `timeline`
/// (-1 when static), in the order logged.
fn rows<'a>(
    dump: &'a Value,
    entity: &str,
    component: &str,
    timeline: &str,
) -> Vec<(i64, &'a Value)> {
    let mut out = Vec::new();
    for c in chunks(dump, entity) {
        let Some(values) = c["components"][component].as_array() else {
            continue;
        };
        let times = c["timelines"][timeline].as_array();
        for (i, v) in values.iter().enumerate() {
            if v.is_null() {
                continue;
            }
            let t = times.and_then(|t| t[i].as_i64()).unwrap_or(-1);
            out.push((t, v));
        }
    }
    out.sort_by_key(|(t, _)| *t);
    out
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The one row of `component` of `entity` at `time`.
fn at(dump: &Value, entity: &str, component: &str, timeline: &str, time: i64) -> Vec<f64> {
    let found: Vec<_> = rows(dump, entity, component, timeline)
        .into_iter()
        .filter(|(t, _)| *t == time)
        .collect();
    assert_eq!(found.len(), 1, "{entity} {component} at {timeline} {time}");
    numbers(found[0].1)
}

fn assert_same(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    let off = got
        .iter()
        .zip(want)
        .filter(|(a, b)| !(a == b || (a.is_nan() && b.is_nan()) || (**a - **b).abs() < 1e-6))
        .count();
    assert_eq!(off, 0, "{what}: {off} values differ");
}

#[test]
fn infer_rrd_holds_each_scene_on_the_scene_timeline_with_the_ply_values() {
    let dir = tempfile::tempdir().unwrap();
    let root = repo_root();
    let scenes = [
        root.join("sample_scenes/eval/eval_000.ply"),
        root.join("sample_scenes/eval/eval_001.ply"),
    ];
    let (out, rrd) = (dir.path().join("pred"), dir.path().join("infer.rrd"));
    let model = root.join("sample_scenes/model");
    travlab_ok(&[
        "infer",
        "--model",
        s(&model),
        "--out",
        s(&out),
        "--rrd",
        s(&rrd),
        s(&scenes[0]),
        s(&scenes[1]),
    ]);
    let d = rrd_dump(&rrd);
    for (i, name) in ["eval_000", "eval_001"].iter().enumerate() {
        let i = i as i64;
        let ply = out.join(format!("{name}.ply"));
        let e = |view: &str| format!("/scene/{name}/{view}");
        // Positions once per view, with the scene's every point.
        let n = ply_column(&ply, "pred_label").len();
        for view in ["labels", "s", "t", "T", "margin", "proxy"] {
            let pos = rows(&d, &e(view), "Points3D:positions", "scene");
            assert_eq!(pos.len(), 1, "{view}: positions sent once");
            assert_eq!(pos[0].0, i, "{view} on the scene timeline");
            assert_eq!(pos[0].1.as_array().unwrap().len(), n, "{view}: every point");
        }
        // Each view's values are the PLY's column.
        for (view, component, column) in [
            ("s", "Points3D:class_ids", "pred_label"),
            ("t", "t", "pred_traversability"),
            ("T", "T", "pred_masked_traversability"),
            ("margin", "margin", "pred_margin"),
            ("proxy", "Points3D:class_ids", "pred_proxy"),
            ("labels", "Points3D:class_ids", "label"),
        ] {
            let logged = at(&d, &e(view), component, "scene", i);
            assert_same(&logged, &ply_column(&ply, column), view);
        }
        // Each point of t and T has a colour.
        assert_eq!(at(&d, &e("t"), "Points3D:colors", "scene", i).len(), n);
    }
    // The second scene clears the first.
    assert!(!rows(&d, "/scene/eval_000", "Clear:is_recursive", "scene").is_empty());
    // Class contexts: the labels' and the 256 proxies'.
    let ctx = rows(
        &d,
        "/scene/eval_000/proxy",
        "AnnotationContext:context",
        "scene",
    );
    assert_eq!(ctx.len(), 1);
    let text = ctx[0].1.to_string();
    assert!(
        text.contains("pos 17") && text.contains("neg 3"),
        "proxy names"
    );
    assert!(
        rows(&d, "/scene/eval_000", "AnnotationContext:context", "scene")[0]
            .1
            .to_string()
            .contains("non-traversable")
    );
    // The bank: 256 proxies in 3-D, occupancy over the scenes logged so far.
    let proxies = at(&d, "/bank/proxies", "Points3D:class_ids", "scene", 1);
    assert_eq!(proxies.len(), 256);
    let occupancy = rows(&d, "/bank/occupancy", "BarChart:values", "scene");
    assert_eq!(occupancy.len(), 2);
    let total = |row: &Value| numbers(&row[0]["buffer"]).iter().sum::<f64>();
    assert_eq!(
        total(occupancy[0].1),
        80_000.0,
        "every point of the first scene"
    );
    assert_eq!(total(occupancy[1].1), 160_000.0, "and of the second");
    let pairs = at(
        &d,
        "/health/cross_pairs_above_0_9",
        "Scalars:scalars",
        "scene",
        0,
    );
    assert_eq!(pairs.len(), 1);
    // A blueprint comes with it.
    assert_has_blueprint(&d);
}

#[test]
fn train_rrd_holds_curves_health_bank_and_the_eval_scene_each_epoch() {
    let dir = tempfile::tempdir().unwrap();
    let (set, config) = small(dir.path(), 3, 6000);
    let (model, rrd) = (dir.path().join("model"), dir.path().join("train.rrd"));
    let out = train(&set, &model, &config, "3", &["--rrd", s(&rrd)]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("logging took"), "{stderr}");
    let d = rrd_dump(&rrd);
    let reports: Vec<Value> = fs::read_to_string(model.join("reports.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // Every loss term on every step, equal to the reports.
    for (path, key) in [
        ("/loss/total", "loss"),
        ("/loss/regression", "regression"),
        ("/loss/segmentation", "segmentation"),
        ("/loss/unlabeled", "unlabeled"),
        ("/train/learning_rate", "learning_rate"),
    ] {
        let r = rows(&d, path, "Scalars:scalars", "step");
        assert_eq!(r.len(), reports.len(), "{path}: one a step");
        for ((t, v), rep) in r.iter().zip(&reports) {
            assert_eq!(*t, rep["step"].as_i64().unwrap());
            assert!(
                (numbers(v)[0] - rep[key].as_f64().unwrap()).abs() < 1e-9,
                "{path}"
            );
        }
    }
    // Per epoch: empty proxies, health, the bank.
    let ends: Vec<&Value> = reports.iter().filter(|r| r["epoch_end"] == true).collect();
    assert_eq!(ends.len(), 3);
    let empty = rows(&d, "/train/empty_proxies", "Scalars:scalars", "step");
    assert_eq!(empty.len(), 3);
    for ((t, v), rep) in empty.iter().zip(&ends) {
        assert_eq!(*t, rep["step"].as_i64().unwrap());
        assert_eq!(numbers(v)[0], rep["empty_proxies"].as_f64().unwrap());
    }
    let pairs = rows(
        &d,
        "/health/cross_pairs_above_0_9",
        "Scalars:scalars",
        "step",
    );
    assert_eq!(pairs.len(), 3);
    for ((_, v), rep) in pairs.iter().zip(&ends) {
        assert_eq!(
            numbers(v)[0],
            rep["bank"]["cross_pairs_above_0_9"].as_f64().unwrap()
        );
    }
    assert_eq!(
        rows(&d, "/health/reinitialised", "Scalars:scalars", "step").len(),
        3
    );
    let bank = rows(&d, "/bank/proxies", "Points3D:positions", "step");
    assert_eq!(bank.len(), 3);
    assert_eq!(bank[0].1.as_array().unwrap().len(), 16, "2 x 8 proxies");
    // The eval scene: ground truth at step 0, a prediction at the last
    // epoch at least (others as the time budget allows), all points.
    let eval = set.join("eval/eval_000.ply");
    let n = ply_column(&eval, "label").len();
    let truth = rows(&d, "/scene/eval_000/truth", "Points3D:class_ids", "step");
    assert_eq!(truth.len(), 1);
    assert_eq!(truth[0].0, 0);
    assert_same(&numbers(truth[0].1), &ply_column(&eval, "label"), "truth");
    let s_rows = rows(&d, "/scene/eval_000/s", "Points3D:class_ids", "step");
    let last = ends[2]["step"].as_i64().unwrap();
    assert_eq!(
        s_rows.last().unwrap().0,
        last,
        "the last epoch's prediction"
    );
    assert_eq!(numbers(s_rows.last().unwrap().1).len(), n);
    // The last epoch's s is the saved model's prediction.
    let pred = dir.path().join("pred.ply");
    travlab_ok(&["infer", "--model", s(&model), "--out", s(&pred), s(&eval)]);
    assert_same(
        &numbers(s_rows.last().unwrap().1),
        &ply_column(&pred, "pred_label"),
        "s",
    );
    assert_has_blueprint(&d);
}

#[test]
fn bad_sinks_are_one_line_and_do_not_stop_training() {
    let dir = tempfile::tempdir().unwrap();
    let (set, config) = small(dir.path(), 4, 3000);
    let model = dir.path().join("model");
    let unwritable = Path::new("/nonexistent-dir/x.rrd");
    let sinks = [
        "--connect",
        "rerun+http://127.0.0.1:1/proxy",
        "--rrd",
        s(unwritable),
    ];
    let out = train(&set, &model, &config, "1", &sinks);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "training goes on: {stderr}");
    assert!(model.join("model.safetensors").is_file());
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("training goes on without it"))
        .collect();
    assert_eq!(lines.len(), 2, "{stderr}");
    assert!(
        lines[0].contains("nobody listens at 127.0.0.1:1"),
        "{}",
        lines[0]
    );
    assert!(
        lines[1].contains("/nonexistent-dir/x.rrd: cannot write it"),
        "{}",
        lines[1]
    );
    // Inference, asked for a recording it cannot make, stops before it starts.
    let scene = set.join("eval/eval_000.ply");
    let e = travlab_err(&[
        "infer",
        "--model",
        s(&model),
        "--out",
        s(&dir.path().join("p")),
        "--rrd",
        s(unwritable),
        s(&scene),
    ]);
    assert!(e.contains("cannot write it"), "{e}");
    assert!(!dir.path().join("p").join("eval_000.ply").exists());
}
