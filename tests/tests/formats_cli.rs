//! PCD and LAS/LAZ as a user meets them: files written by other tools
//! (laspy, pypcd4) read and matched, conversions between every format,
//! a scene set that mixes them trained and predicted, bad files refused.

use std::fs;
use std::path::Path;
use std::process::Command;

use serde_json::Value;
use travlab_core::io::las::asprs_class_map;
use travlab_core::io::read_scene;
use travlab_core::{Label, Role};
use travlab_tests::{
    formats_python, repo_root, s, synth_small_set, train_args, travlab_err, travlab_ok,
};

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn files_written_by_laspy_and_pypcd4_are_read_and_match() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(formats_python())
        .arg(repo_root().join("tests/other_writers.py"))
        .arg(dir.path())
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let expected: Value =
        serde_json::from_str(&fs::read_to_string(dir.path().join("expected.json")).unwrap())
            .unwrap();
    for (name, want) in expected.as_object().unwrap() {
        let path = dir.path().join(name);
        let info: Value = serde_json::from_str(&travlab_ok(&["info", s(&path), "--json"])).unwrap();
        assert_eq!(info["points"], 1000, "{name}");
        let file = read_scene(&path).unwrap();
        let scene = &file.scene;
        let xyz: Vec<Vec<f64>> = want["xyz"].as_array().unwrap().iter().map(floats).collect();
        // Survey coordinates at centimetres stay within their scale.
        for (i, (p, w)) in scene.positions_m.iter().zip(&xyz).enumerate() {
            for a in 0..3 {
                let got = scene.origin_m[a] + f64::from(p[a]);
                assert!(
                    (got - w[a]).abs() < 1e-3,
                    "{name} point {i}: {got} vs {}",
                    w[a]
                );
            }
        }
        let intensity = scene.intensity.as_ref().unwrap();
        for (got, w) in intensity.iter().zip(floats(&want["intensity"])) {
            assert!((f64::from(*got) - w).abs() < 1e-6, "{name}: {got} vs {w}");
        }
        if let Some(classes) = want.get("class") {
            let ids: Vec<u16> = floats(classes).iter().map(|&c| c as u16).collect();
            assert_eq!(scene.class_ids.as_deref(), Some(ids.as_slice()), "{name}");
            let labels = asprs_class_map().labels(&ids, Role::Eval);
            let converted = dir.path().join(format!("{name}.ply"));
            travlab_ok(&["convert", s(&path), s(&converted)]);
            assert_eq!(
                read_scene(&converted).unwrap().scene.labels,
                labels,
                "{name}"
            );
        } else {
            let labels: Vec<Label> = floats(&want["label"])
                .iter()
                .map(|&l| Label::from_u8(l as u8).unwrap())
                .collect();
            assert_eq!(scene.labels, labels, "{name}");
        }
    }
}

/// A PCD with two NaN points (an organised cloud's holes) among three.
fn pcd_with_holes(path: &Path) {
    fs::write(
        path,
        "# written by hand\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n\
         COUNT 1 1 1 1\nWIDTH 5\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 5\nDATA ascii\n\
         1 2 3 0.5\nnan nan nan 0\n4 5 6 0.25\nnan nan nan 0\n7 8 9 1\n",
    )
    .unwrap();
}

#[test]
fn every_format_converts_to_every_other_and_back() {
    let dir = tempfile::tempdir().unwrap();
    let source = repo_root().join("sample_scenes/support/support_000.ply");
    let original = read_scene(&source).unwrap().scene;
    let mut from = source.clone();
    for ext in ["pcd", "laz", "las", "pcd", "ply"] {
        let to = dir.path().join(format!("scene.{ext}"));
        let text = travlab_ok(&["convert", s(&from), s(&to)]);
        assert!(
            text.contains(&format!("{} points", original.len())),
            "{text}"
        );
        from = to;
    }
    let back = read_scene(&from).unwrap().scene;
    assert_eq!(back.len(), original.len());
    for (a, b) in back.positions_m.iter().zip(&original.positions_m) {
        for k in 0..3 {
            let (a, b) = (
                back.origin_m[k] + f64::from(a[k]),
                original.origin_m[k] + f64::from(b[k]),
            );
            assert!((a - b).abs() <= 0.0006, "{a} vs {b}");
        }
    }
    // Labels travel through LAS as classification and back by the ASPRS map.
    assert_eq!(back.labels, original.labels);

    let holes = dir.path().join("holes.pcd");
    pcd_with_holes(&holes);
    let text = travlab_ok(&["info", s(&holes)]);
    assert!(text.contains("points          3\n"), "{text}");
    assert!(
        text.contains("dropped         2 points with a NaN coordinate"),
        "{text}"
    );
    let written = dir.path().join("holes_out.pcd");
    let out = Command::new(travlab_tests::travlab_bin())
        .args(["convert", s(&holes), s(&written)])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("2 points with a NaN coordinate"));
    let head = String::from_utf8_lossy(&fs::read(&written).unwrap()[..300]).to_string();
    assert!(
        head.contains("# ") && head.contains("2 points with a NaN coordinate were dropped"),
        "{head}"
    );
}

#[test]
fn a_scene_set_mixing_ply_pcd_and_laz_trains_and_predicts_in_its_formats() {
    let dir = tempfile::tempdir().unwrap();
    let synth = dir.path().join("synth");
    synth_small_set(&synth, 3, 6000);
    let set = dir.path().join("mixed");
    fs::create_dir_all(&set).unwrap();
    let convert = |from: &str, to: &str| {
        travlab_ok(&["convert", s(&synth.join(from)), s(&set.join(to))]);
    };
    convert("query/query_000.ply", "q0.ply");
    convert("query/query_001.ply", "q1.pcd");
    convert("support/support_000.ply", "s0.laz");
    convert("eval/eval_000.ply", "e0.pcd");
    fs::write(
        set.join("scenes.toml"),
        "query = [\"q0.ply\", \"q1.pcd\"]\nsupport = [\"s0.laz\"]\neval = [\"e0.pcd\"]\n",
    )
    .unwrap();
    // The LAZ support scene is labelled from its classification by the
    // ASPRS map, as brushed labels written to LAS come back.
    let info: Value = serde_json::from_str(&travlab_ok(&["info", s(&set), "--json"])).unwrap();
    let support = &info["support"];
    assert!(support["positive"].as_u64().unwrap() > 0, "{support}");
    assert!(support["negative"].as_u64().unwrap() > 0, "{support}");
    let config = dir.path().join("small.toml");
    fs::write(
        &config,
        "steps_per_epoch = 0\npatch_points = 1024\nwarmup_epochs = 1\n[proxy]\nper_class = 8\n",
    )
    .unwrap();
    let model = dir.path().join("model");
    travlab_ok(&train_args(&set, &model, &config, &["--epochs", "2"]));
    let out = dir.path().join("pred");
    let text = travlab_ok(&[
        "infer",
        "--model",
        s(&model),
        "--out",
        s(&out),
        s(&set.join("e0.pcd")),
        s(&set.join("s0.laz")),
    ]);
    assert!(
        text.contains("s0.ply (LAS has no room for pred_* fields"),
        "{text}"
    );
    let pred = fs::read(out.join("e0.pcd")).unwrap();
    let head = String::from_utf8_lossy(&pred[..400]).to_string();
    assert!(
        head.contains("pred_label") && head.contains("pred_proxy"),
        "{head}"
    );
    assert!(out.join("s0.ply").is_file());
}

#[test]
fn bad_pcd_and_las_files_give_one_line_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let good_las = dir.path().join("good.las");
    travlab_ok(&[
        "convert",
        s(&repo_root().join("sample_scenes/eval/eval_000.ply")),
        s(&good_las),
    ]);
    let bytes = fs::read(&good_las).unwrap();
    let truncated = dir.path().join("truncated.las");
    fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let e = travlab_err(&["info", s(&truncated)]);
    assert!(e.contains("truncated.las"), "{e}");
    let laz = dir.path().join("garbage.laz");
    fs::write(&laz, b"LASF but nothing after it").unwrap();
    assert!(travlab_err(&["info", s(&laz)]).contains("garbage.laz"));
    // laz-rs's decoder panics on this one (found by fuzzing): one line, no
    // panic report.
    let corrupt = dir.path().join("corrupt.laz");
    fs::copy(
        repo_root().join("core/src/io/testdata/laz_chunk_table_corrupt.laz"),
        &corrupt,
    )
    .unwrap();
    let e = travlab_err(&["info", s(&corrupt)]);
    assert!(
        e.contains("corrupt.laz") && e.contains("corrupt point data") && e.lines().count() == 1,
        "{e}"
    );
    let pcd = dir.path().join("short.pcd");
    fs::write(
        &pcd,
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000000\nHEIGHT 1\n\
         POINTS 1000000\nDATA binary\n\0\0\0\0",
    )
    .unwrap();
    let e = travlab_err(&["info", s(&pcd)]);
    assert!(e.contains("short.pcd") && e.contains("truncated"), "{e}");
    let e = travlab_err(&[
        "convert",
        s(&good_las),
        s(&dir.path().join("x.las")),
        "--las-negative-class",
        "2",
    ]);
    assert!(e.contains("cannot be written as class 2"), "{e}");
}
