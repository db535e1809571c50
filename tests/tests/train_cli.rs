//! `travlab train`, `infer` and `eval --model` as a user runs them, on a
//! small synthetic set with a small configuration.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;
use travlab_core::io::read_scene;
use travlab_tests::{
    kitti_sequence, ply_u8_column, repo_root, s, synth_small_set, train_args, travlab, travlab_err,
    travlab_ok,
};

const SMALL: &str = "steps_per_epoch = 0\npatch_points = 1024\nwarmup_epochs = 1\nlearning_rate = 0.005\nem_components = 4\n[proxy]\nper_class = 8\n";

/// A small set and config in `dir`: (set, model folder to write, config).
fn small(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    (small_set(dir), dir.join("model"), dir.join("small.toml"))
}

fn small_set(dir: &Path) -> PathBuf {
    let set = dir.join("set");
    synth_small_set(&set, 3, 6000);
    fs::write(dir.join("small.toml"), SMALL).unwrap();
    set
}

/// `travlab train --scenes SET --out MODEL --config CONFIG EXTRA...`, which must succeed.
fn train(set: &Path, model: &Path, config: &Path, extra: &[&str]) {
    travlab_ok(&train_args(set, model, config, extra));
}

/// `travlab infer --model MODEL --out OUT SCENE`, which must succeed.
fn infer(model: &Path, out: &Path, scene: &Path) {
    travlab_ok(&["infer", "--model", s(model), "--out", s(out), s(scene)]);
}

fn report_lines(model: &Path) -> Vec<Value> {
    fs::read_to_string(model.join("reports.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// The network steps a run states (its first and last lines) and reports.
fn network_steps(set: &Path, model: &Path, config: &Path, objective: &str) -> [u64; 3] {
    let out = travlab(&train_args(
        set,
        model,
        config,
        &["--objective", objective, "--epochs", "2"],
    ));
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stated = |before: &str| -> u64 {
        let at = stderr
            .find(before)
            .unwrap_or_else(|| panic!("{before:?} in {stderr}"));
        let digits: String = stderr[..at]
            .chars()
            .rev()
            .skip(1)
            .take_while(char::is_ascii_digit)
            .collect();
        digits.chars().rev().collect::<String>().parse().unwrap()
    };
    let reports = report_lines(model);
    let reported = reports.last().unwrap()["network_steps"].as_u64().unwrap();
    let trained = reports.iter().filter(|r| r["warmup"] == false).count() as u64;
    assert_eq!(reported, trained, "{objective}");
    [
        stated("network steps"),
        stated("network steps); model"),
        reported,
    ]
}

#[test]
fn runs_state_their_network_steps_and_the_warmup_on_top_equals_them() {
    let dir = tempfile::tempdir().unwrap();
    let (set, model, config) = small(dir.path());
    // Two query scenes: two steps an epoch; one epoch of warm-up.
    assert_eq!(
        network_steps(&set, &model, &config, "supervised"),
        [4, 4, 4]
    );
    assert_eq!(network_steps(&set, &model, &config, "proxy"), [2, 2, 2]);
    let on_top = dir.path().join("on_top.toml");
    fs::write(&on_top, format!("warmup_on_top = true\n{SMALL}")).unwrap();
    assert_eq!(network_steps(&set, &model, &on_top, "proxy"), [4, 4, 4]);
    assert_eq!(report_lines(&model).len(), 6, "the warm-up's epoch on top");
    assert_eq!(
        network_steps(&set, &model, &on_top, "supervised"),
        [4, 4, 4]
    );
}

#[test]
fn a_protocol_is_the_base_the_config_file_lays_its_keys_over() {
    let dir = tempfile::tempdir().unwrap();
    let set = small_set(dir.path());
    let model = dir.path().join("paper");
    // Only the patch and the bank's size from the file; the rest the paper's.
    let tiny = dir.path().join("tiny.toml");
    fs::write(
        &tiny,
        "epochs = 2\nwarmup_epochs = 1\npatch_points = 512\n[proxy]\nper_class = 8\n",
    )
    .unwrap();
    train(&set, &model, &tiny, &["--protocol", "paper"]);
    let info: Value =
        serde_json::from_str(&fs::read_to_string(model.join("model.json")).unwrap()).unwrap();
    let c = &info["config"];
    assert_eq!(c["learning_rate"], 1e-4, "{c}");
    assert_eq!(c["proxy_learning_rate_factor"], 1.0, "{c}");
    assert_eq!(
        (c["steps_per_epoch"].as_u64(), c["patch_points"].as_u64()),
        (Some(0), Some(512))
    );
    assert_eq!(c["warmup_on_top"], false);
    assert_eq!(c["membership_epochs"], 0);
    let e = travlab_err(&[
        "train",
        "--scenes",
        s(&set),
        "--out",
        s(&model),
        "--protocol",
        "papers",
    ]);
    assert!(
        e.contains("unknown protocol 'papers': use one of paper, fast"),
        "{e}"
    );
}

#[test]
fn train_resume_infer_and_eval() {
    let dir = tempfile::tempdir().unwrap();
    let (set, model, config) = small(dir.path());
    train(&set, &model, &config, &["--epochs", "2", "--seed", "5"]);
    for f in ["model.safetensors", "model.json", "checkpoint/trainer.json"] {
        assert!(model.join(f).is_file(), "{f}");
    }
    let reports = report_lines(&model);
    assert_eq!(reports.len(), 4, "2 epochs of 2 query scenes");
    assert!(
        reports
            .iter()
            .all(|r| r["loss"].as_f64().unwrap().is_finite())
    );
    assert_eq!(reports[0]["warmup"], true);
    assert_eq!(reports[3]["epoch_end"], true);
    // Each epoch's end reports the bank's health; other steps do not.
    for r in &reports {
        assert_eq!(r["epoch_end"] == true, r.get("bank").is_some(), "{r}");
    }
    let bank = &reports[3]["bank"];
    assert_eq!(bank["positive"]["proxies"], 8, "{bank}");
    assert_eq!(bank["negative"]["proxies"], 8, "{bank}");
    let occupied = bank["positive"]["occupied"].as_u64().unwrap()
        + bank["negative"]["occupied"].as_u64().unwrap();
    assert_eq!(
        occupied,
        16 - reports[3]["empty_proxies"].as_u64().unwrap(),
        "occupied and empty proxies add up: {bank}"
    );

    // A finished run says so; --epochs lengthens it.
    let e = travlab_err(&["train", "--scenes", s(&set), "--out", s(&model), "--resume"]);
    assert!(e.contains("all its 2 epochs"), "{e}");
    travlab_ok(&[
        "train",
        "--scenes",
        s(&set),
        "--out",
        s(&model),
        "--resume",
        "--epochs",
        "3",
    ]);
    let reports = report_lines(&model);
    assert_eq!(reports.len(), 6);
    assert_eq!(reports[5]["step"], 6);
    assert_eq!(reports[5]["epoch"], 2);
    let info: Value =
        serde_json::from_str(&fs::read_to_string(model.join("model.json")).unwrap()).unwrap();
    assert_eq!(info["config"]["objective"], "traverse");
    assert_eq!(info["config"]["patch_points"], 1024);
    assert_eq!(info["config"]["epochs"], 3);

    // Inference writes the scene's own properties plus pred_*.
    let eval_scene = set.join("eval/eval_000.ply");
    let out = dir.path().join("pred");
    infer(&model, &out, &eval_scene);
    let original = read_scene(&eval_scene).unwrap();
    let predicted = read_scene(&out.join("eval_000.ply")).unwrap();
    assert_eq!(predicted.scene.positions_m, original.scene.positions_m);
    assert_eq!(predicted.scene.labels, original.scene.labels);
    let names: Vec<&str> = predicted
        .properties
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    for (name, ty) in [
        ("pred_label", "uchar"),
        ("pred_traversability", "float"),
        ("pred_masked_traversability", "float"),
        ("pred_margin", "float"),
        ("pred_proxy", "int"),
    ] {
        assert!(
            predicted
                .properties
                .contains(&(name.to_string(), ty.to_string())),
            "{name} {ty} in {names:?}"
        );
    }
    // The same model predicts the same file twice.
    let again = dir.path().join("again.ply");
    travlab_ok(&[
        "infer",
        "--model",
        s(&model),
        "--out",
        s(&again),
        s(&eval_scene),
    ]);
    assert_eq!(
        fs::read(&again).unwrap(),
        fs::read(out.join("eval_000.ply")).unwrap()
    );

    let m: Value = serde_json::from_str(&travlab_ok(&[
        "eval",
        "--scenes",
        s(&set),
        "--model",
        s(&model),
        "--json",
    ]))
    .unwrap();
    for key in ["miou", "iou_positive", "iou_negative", "tpe"] {
        let v = m[key].as_f64().unwrap_or_else(|| panic!("{key} in {m}"));
        assert!((0.0..=1.0).contains(&v), "{key} = {v}");
    }
    assert_eq!(m["scenes"], 1);
    let text = travlab_ok(&["eval", "--scenes", s(&set), "--model", s(&model)]);
    assert!(text.contains("traverse") && text.contains("mIoU"), "{text}");
}

#[test]
fn a_fine_tune_goes_on_from_a_model_with_its_configuration() {
    let dir = tempfile::tempdir().unwrap();
    let (set, model, config) = small(dir.path());
    train(&set, &model, &config, &["--epochs", "2"]);
    let tuned = dir.path().join("tuned");
    let over = dir.path().join("over.toml");
    fs::write(&over, "patch_points = 512\n").unwrap();
    let args = [
        "train",
        "--scenes",
        s(&set),
        "--from",
        s(&model),
        "--out",
        s(&tuned),
        "--epochs",
        "1",
        "--learning-rate",
        "0.001",
        "--config",
        s(&over),
    ];
    travlab_ok(&args);
    let info: Value =
        serde_json::from_str(&fs::read_to_string(tuned.join("model.json")).unwrap()).unwrap();
    let c = &info["config"];
    assert_eq!(c["epochs"], 1);
    assert_eq!(c["learning_rate"], 0.001);
    assert_eq!(c["warmup_epochs"], 0);
    assert_eq!(
        c["patch_points"], 512,
        "the file's key laid over the model's"
    );
    assert_eq!(c["proxy"]["per_class"], 8, "the model's own kept");
    let reports = report_lines(&tuned);
    assert_eq!(reports.len(), 2);
    assert!(
        reports
            .iter()
            .all(|r| r["reinitialised"] == 0 && r["warmup"] == false)
    );
    let eval = travlab_ok(&["eval", "--scenes", s(&set), "--model", s(&tuned), "--json"]);
    assert!(eval.contains("miou"), "{eval}");
    // What a fine-tune cannot take.
    let refused = |out: &Path, extra: &[&str]| {
        let mut args = vec!["train", "--scenes", s(&set), "--out", s(out)];
        args.extend(extra);
        travlab_err(&args)
    };
    let e = refused(&model, &["--from", s(&model)]);
    assert!(e.contains("folder of its own"), "{e}");
    let e = refused(&tuned, &["--from", s(&model), "--seed", "3"]);
    assert!(e.contains("do not apply"), "{e}");
    let e = refused(&tuned, &["--learning-rate", "0.1"]);
    assert!(e.contains("--from"), "{e}");
}

#[test]
fn the_supervised_baseline_trains_and_predicts() {
    let dir = tempfile::tempdir().unwrap();
    let (set, model, config) = small(dir.path());
    train(
        &set,
        &model,
        &config,
        &["--epochs", "1", "--objective", "supervised"],
    );
    let out = dir.path().join("p.ply");
    infer(&model, &out, &set.join("eval/eval_000.ply"));
    let pred = read_scene(&out).unwrap();
    assert!(pred.properties.iter().any(|(n, _)| n == "pred_proxy"));
}

#[test]
fn training_and_inference_errors_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let set = repo_root().join("sample_scenes");
    let out = dir.path().join("m");
    // `travlab train --scenes SET --out OUT EXTRA...`, which must fail.
    let train_err = |scenes: &Path, extra: &[&str]| {
        let mut args = vec!["train", "--scenes", s(scenes), "--out", s(&out)];
        args.extend(extra);
        travlab_err(&args)
    };
    let e = train_err(&set, &["--objective", "best"]);
    assert!(
        e.contains("unknown objective 'best'") && e.contains("traverse-no-reinit"),
        "{e}"
    );
    let bad = dir.path().join("bad.toml");
    fs::write(&bad, "epoch = 3\n").unwrap();
    let e = train_err(&set, &["--config", s(&bad)]);
    assert!(e.contains("bad.toml") && e.contains("epoch"), "{e}");
    fs::write(&bad, "epochs = 0\n").unwrap();
    let e = train_err(&set, &["--config", s(&bad)]);
    assert!(e.contains("epochs"), "{e}");
    let e = train_err(&set, &["--resume"]);
    assert!(e.contains("no checkpoint"), "{e}");
    let empty = dir.path().join("empty");
    fs::create_dir(&empty).unwrap();
    fs::write(empty.join("scenes.toml"), "").unwrap();
    let e = train_err(&empty, &[]);
    assert!(e.contains("no query scenes"), "{e}");

    let scene = set.join("eval/eval_000.ply");
    let e = travlab_err(&[
        "infer",
        "--model",
        s(&out),
        "--out",
        s(dir.path()),
        s(&scene),
    ]);
    assert!(e.contains("model.json"), "{e}");
    let e = travlab_err(&["eval", "--scenes", s(&set), "--model", s(&out)]);
    assert!(e.contains("model.json"), "{e}");
    let e = travlab_err(&[
        "eval",
        "--scenes",
        s(&set),
        "--model",
        s(&out),
        "--heuristic",
    ]);
    assert!(e.contains("not both"), "{e}");
}

#[test]
fn semantickitti_trains_segmentation_alone() {
    // Real scans carry class ids, no traversability: the regression term is
    // left out and eval reports no TPE.
    let dir = tempfile::tempdir().unwrap();
    let scans = kitti_sequence().join("velodyne");
    let scan = |n: &str| scans.join(format!("{n}.bin")).display().to_string();
    fs::write(
        dir.path().join("scenes.toml"),
        format!(
            "query = [\"{}\"]\nsupport = [\"{}\"]\neval = [\"{}\"]\n",
            scan("000000"),
            scan("000003"),
            scan("000004")
        ),
    )
    .unwrap();
    fs::write(dir.path().join("small.toml"), SMALL).unwrap();
    let model = dir.path().join("model");
    train(
        dir.path(),
        &model,
        &dir.path().join("small.toml"),
        &["--epochs", "2"],
    );
    let reports = report_lines(&model);
    assert_eq!(reports.len(), 2);
    assert!(
        reports.iter().all(|r| r["regression"] == 0.0),
        "{reports:?}"
    );
    // Segmentation trains: from a loss to less (at 100x, the proxies can
    // separate the support's labels within the warm-up: down to 0).
    let seg: Vec<f64> = reports
        .iter()
        .map(|r| r["segmentation"].as_f64().unwrap())
        .collect();
    assert!(
        seg[0] > 0.0 && seg.iter().all(|s| s.is_finite() && *s <= seg[0]),
        "{seg:?}"
    );
    let m: Value = serde_json::from_str(&travlab_ok(&[
        "eval",
        "--scenes",
        s(dir.path()),
        "--model",
        s(&model),
        "--json",
    ]))
    .unwrap();
    assert!(m["tpe"].is_null(), "{m}");
    assert!(m["miou"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_denser_copy_of_a_scene_is_predicted_as_the_scene() {
    use travlab_core::Scene;
    use travlab_core::io::ply::write_ply;
    let dir = tempfile::tempdir().unwrap();
    // The bundled model and an eval scene of its set, with intensity.
    let model = repo_root().join("sample_scenes/model");
    let info: Value =
        serde_json::from_str(&fs::read_to_string(model.join("model.json")).unwrap()).unwrap();
    let spacing = info["config"]["point_spacing_m"].as_f64().unwrap() as f32;
    assert!(spacing > 0.0, "the model records its spacing: {spacing}");
    let eval = repo_root().join("sample_scenes/eval/eval_000.ply");
    let scene = read_scene(&eval).unwrap().scene;
    let n = scene.len();
    let mut original = Scene::from_positions(scene.positions_m.clone());
    original.intensity = scene.intensity.clone();
    // The scene's points, then three copies of them jittered by up to a
    // fifth of the spacing: four times as dense.
    let mut positions = original.positions_m.clone();
    for copy in 1..4u32 {
        positions.extend(original.positions_m.iter().enumerate().map(|(i, p)| {
            let h = (i as u32)
                .wrapping_mul(2_654_435_761)
                .wrapping_add(copy * 40_503);
            let jitter = |v: u32| ((v % 1000) as f32 / 1000.0 - 0.5) * 0.4 * spacing;
            [p[0] + jitter(h), p[1] + jitter(h / 1000), p[2]]
        }));
    }
    let mut dense = Scene::from_positions(positions);
    dense.intensity = Some(original.intensity.clone().unwrap().repeat(4));
    let write = |scene: &Scene, name: &str| {
        let path = dir.path().join(name);
        let mut bytes = Vec::new();
        write_ply(scene, &[], &mut bytes).unwrap();
        fs::write(&path, bytes).unwrap();
        path
    };
    let (original_path, dense_path) = (write(&original, "scene.ply"), write(&dense, "dense.ply"));
    let (a, b) = (dir.path().join("a.ply"), dir.path().join("b.ply"));
    infer(&model, &a, &original_path);
    let said = travlab_ok(&[
        "infer",
        "--model",
        s(&model),
        "--out",
        s(&b),
        s(&dense_path),
    ]);
    assert!(
        said.contains("denser than the model's point spacing") && said.contains("thinned to"),
        "{said}"
    );
    // The same model without a recorded spacing predicts the copy at its grid.
    let unscaled = dir.path().join("unscaled");
    fs::create_dir_all(&unscaled).unwrap();
    fs::copy(
        model.join("model.safetensors"),
        unscaled.join("model.safetensors"),
    )
    .unwrap();
    let json = fs::read_to_string(model.join("model.json")).unwrap();
    let at = json.find("\"point_spacing_m\": ").unwrap() + "\"point_spacing_m\": ".len();
    let end = at + json[at..].find(',').unwrap();
    fs::write(
        unscaled.join("model.json"),
        format!("{}0.0{}", &json[..at], &json[end..]),
    )
    .unwrap();
    let c = dir.path().join("c.ply");
    infer(&unscaled, &c, &dense_path);
    let la = ply_u8_column(&a, "pred_label");
    let agree = |p: &Path| {
        let lb = ply_u8_column(p, "pred_label");
        assert_eq!((la.len(), lb.len()), (n, 4 * n));
        (0..n).filter(|&i| la[i] == lb[i]).count() as f64 / n as f64
    };
    let (brought, unbrought) = (agree(&b), agree(&c));
    // Measured 0.939 (thinned) against 0.8 at the grid: the rest are points
    // by a class boundary that take a jittered neighbour's label.
    assert!(
        brought >= 0.93 && brought >= unbrought + 0.1,
        "labels kept in the denser copy: {brought:.3} brought to the model's spacing, {unbrought:.3} at the grid"
    );
}
