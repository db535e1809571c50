//! `travlab info`, `convert` and `synth` as a user runs them, on generated
//! scenes and on the real SemanticKITTI scans in ../shared/real_scans.

use std::fs;

use serde_json::Value;
use travlab_core::{Label, io};
use travlab_tests::{kitti_sequence, s, synth_small_set, travlab_err, travlab_ok};

#[test]
fn info_on_a_real_semantickitti_scan_matches_its_readme() {
    let scan = kitti_sequence().join("velodyne/000000.bin");
    let out = travlab_ok(&["info", s(&scan), "--json"]);
    let info: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(info["points"], 124_668);
    assert_eq!(info["format"], "semantickitti");
    let classes = info["classes"].as_array().unwrap();
    let count = |id: u64| {
        classes
            .iter()
            .find(|c| c["id"] == id)
            .map(|c| c["count"].as_u64().unwrap())
    };
    // The histogram printed in real_scans/README.md.
    for (id, n) in [
        (0, 2184),
        (1, 4),
        (10, 4234),
        (40, 34228),
        (44, 3268),
        (48, 26360),
        (50, 18268),
        (60, 1053),
        (70, 27123),
        (72, 2964),
        (255, 88),
    ] {
        assert_eq!(count(id), Some(n), "class {id}");
    }
    // Default class map: road, parking, sidewalk, other-ground, lane-marking, terrain.
    let positive = 34228 + 3268 + 26360 + 1053 + 2964;
    assert_eq!(info["labels"]["positive"], positive);
    assert_eq!(info["labels"]["unlabeled"], 2184 + 4);
    assert_eq!(info["labels"]["negative"], 124_668 - positive - 2188);
    let text = travlab_ok(&["info", s(&scan)]);
    assert!(text.contains("road") && text.contains("124668"), "{text}");
    // A scan without labels still reads.
    let bare = travlab_ok(&[
        "info",
        s(&kitti_sequence().join("velodyne/000003.bin")),
        "--json",
    ]);
    let bare: Value = serde_json::from_str(&bare).unwrap();
    assert_eq!(bare["points"], 124_167);
    assert_eq!(bare["labels_from"], "none");
}

#[test]
fn convert_semantickitti_to_ply_and_back_is_lossless() {
    let dir = tempfile::tempdir().unwrap();
    let scan = kitti_sequence().join("velodyne/000000.bin");
    let ply = dir.path().join("scan.ply");
    travlab_ok(&["convert", s(&scan), s(&ply)]);
    let original = travlab_core::sceneset::read_labelled(&scan).unwrap().scene;
    let converted = io::read_scene(&ply).unwrap();
    assert!(converted.labels_from_file);
    assert_eq!(
        converted.scene, original,
        "PLY keeps positions, remission, labels and class ids"
    );
    // And back into the dataset layout.
    let back = dir.path().join("seq/velodyne/000000.bin");
    fs::create_dir_all(back.parent().unwrap()).unwrap();
    travlab_ok(&["convert", s(&ply), s(&back)]);
    assert_eq!(
        fs::read(&back).unwrap(),
        fs::read(&scan).unwrap(),
        "the .bin comes back byte for byte"
    );
    let labels = dir.path().join("seq/labels/000000.label");
    let ids = io::kitti::read_labels(&fs::read(labels).unwrap(), original.len()).unwrap();
    assert_eq!(Some(ids), original.class_ids);
}

#[test]
fn convert_ascii_ply_to_binary() {
    let dir = tempfile::tempdir().unwrap();
    let ascii = dir.path().join("a.ply");
    fs::write(
        &ascii,
        "ply\nformat ascii 1.0\ncomment from a text editor\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nproperty uchar label\nend_header\n352000.5 5600000.25 120 255 1\n352001.5 5600001.25 121 0 2\n352002.5 5600002.25 122 9 0\n",
    )
    .unwrap();
    let bin = dir.path().join("b.ply");
    travlab_ok(&["convert", s(&ascii), s(&bin)]);
    let info: Value = serde_json::from_str(&travlab_ok(&["info", s(&bin), "--json"])).unwrap();
    assert_eq!(info["format"], "ply binary_little_endian");
    assert_eq!(info["points"], 3);
    assert_eq!(info["bounds_min_m"][0].as_f64().unwrap(), 352000.5);
    assert_eq!(info["bounds_max_m"][1].as_f64().unwrap(), 5600002.25);
    let scene = io::read_scene(&bin).unwrap().scene;
    assert_eq!(
        scene.labels,
        vec![Label::Positive, Label::Negative, Label::Unlabeled]
    );
}

#[test]
fn synth_makes_a_scene_set_that_info_reads() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("set");
    synth_small_set(&out, 4, 20_000);
    assert!(out.join("scenes.toml").is_file());
    let info: Value = serde_json::from_str(&travlab_ok(&["info", s(&out), "--json"])).unwrap();
    assert_eq!(info["query"]["scenes"], 2);
    assert_eq!(info["support"]["scenes"], 1);
    assert_eq!(info["eval"]["scenes"], 1);
    assert_eq!(info["query"]["points"], 40_000);
    assert_eq!(
        info["query"]["negative"], 0,
        "query scenes know only where the robot drove"
    );
    assert!(info["query"]["positive"].as_u64().unwrap() > 0);
    assert!(info["support"]["negative"].as_u64().unwrap() > 0);
    assert_eq!(info["eval"]["unlabeled"], 0);
    assert_eq!(info["support_ratio"], 0.5);
    // The same seed gives the same files.
    let again = dir.path().join("again");
    synth_small_set(&again, 4, 20_000);
    for f in [
        "query/query_000.ply",
        "support/support_000.ply",
        "eval/eval_000.ply",
    ] {
        assert_eq!(
            fs::read(out.join(f)).unwrap(),
            fs::read(again.join(f)).unwrap(),
            "{f}"
        );
    }
    let text = travlab_ok(&["info", s(&out.join("scenes.toml"))]);
    assert!(text.contains("support ratio 0.500"), "{text}");
}

#[test]
fn synth_sequence_writes_scans_in_order_with_ground_truth() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("seq");
    let said = travlab_ok(&[
        "synth",
        "--out",
        s(&out),
        "--sequence",
        "3",
        "--points",
        "6000",
        "--seed",
        "2",
    ]);
    assert!(
        said.contains("sequence") && said.contains("3 scans"),
        "{said}"
    );
    let names: Vec<String> = travlab_core::sequence::scans_in(&out)
        .unwrap()
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["scan_000.ply", "scan_001.ply", "scan_002.ply"]);
    assert!(
        !out.join("scenes.toml").exists(),
        "a sequence, not a scene set"
    );
    let info: Value = serde_json::from_str(&travlab_ok(&[
        "info",
        s(&out.join("scan_001.ply")),
        "--json",
    ]))
    .unwrap();
    assert_eq!(info["points"], 6000, "{info}");
    assert_eq!(
        info["labels"]["unlabeled"], 0,
        "ground truth on every point: {info}"
    );
    let line = travlab_err(&["synth", "--out", s(&out), "--sequence", "0"]);
    assert!(line.contains("at least 1 scan"), "{line}");
}

#[test]
fn scene_set_with_semantickitti_scans_uses_its_class_map() {
    let dir = tempfile::tempdir().unwrap();
    let seq = kitti_sequence();
    // Query only knows road (40); the eval scan is fully labelled.
    let toml = format!(
        "query = [\"{q}\"]\neval = [\"{q}\"]\n[class_map]\npositive = [40, 44, 48, 49, 60, 72]\nignore = [0, 1]\nquery_positive = [40]\n",
        q = seq.join("velodyne/000000.bin").display()
    );
    fs::write(dir.path().join("scenes.toml"), toml).unwrap();
    let info: Value =
        serde_json::from_str(&travlab_ok(&["info", s(dir.path()), "--json"])).unwrap();
    assert_eq!(info["query"]["positive"], 34228);
    assert_eq!(info["query"]["negative"], 0);
    assert_eq!(info["eval"]["positive"], 34228 + 3268 + 26360 + 1053 + 2964);
}

#[test]
fn usage_errors_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let e = travlab_err(&["info", s(&dir.path().join("missing.ply"))]);
    assert!(
        e.contains("missing.ply") && e.contains("No such file"),
        "{e}"
    );
    let e = travlab_err(&["info", s(dir.path())]);
    assert!(e.contains("scenes.toml"), "{e}");
    let e = travlab_err(&[
        "convert",
        s(&dir.path().join("x.ply")),
        s(&dir.path().join("y.xyz")),
    ]);
    assert!(e.contains("unknown output format"), "{e}");
    fs::write(dir.path().join("notes.txt"), "hello").unwrap();
    let e = travlab_err(&["info", s(&dir.path().join("notes.txt"))]);
    assert!(e.contains("unknown scene format"), "{e}");
    fs::write(
        dir.path().join("scenes.toml"),
        "query = [\"q/*.ply\"]\nwhatever = 1\n",
    )
    .unwrap();
    let e = travlab_err(&["info", s(dir.path())]);
    assert!(e.contains("unknown field"), "{e}");
    let e = travlab_err(&["synth", "--out", s(&dir.path().join("o")), "--points", "0"]);
    assert!(e.contains("--points"), "{e}");
}
