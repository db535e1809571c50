//! Every kind of bad file DESIGN.md lists, made by breaking real files:
//! one line on stderr naming the file and the fault, exit code 1, no panic.

use std::fs;
use std::path::{Path, PathBuf};

use travlab_tests::{kitti_sequence, s, travlab_err, travlab_ok};

/// A real binary PLY: the first real scan converted.
fn real_ply(dir: &Path) -> PathBuf {
    let ply = dir.join("real.ply");
    travlab_ok(&[
        "convert",
        s(&kitti_sequence().join("velodyne/000000.bin")),
        s(&ply),
    ]);
    ply
}

fn header_len(bytes: &[u8]) -> usize {
    bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11
}

/// Writes `bytes` as `name` and checks `travlab info` and `convert` refuse it.
fn refuse(dir: &Path, name: &str, bytes: &[u8], expect: &str) {
    let path = dir.join(name);
    fs::write(&path, bytes).unwrap();
    for args in [
        vec!["info", s(&path)],
        vec!["convert", s(&path), s(&dir.join("out.ply"))],
    ] {
        let e = travlab_err(&args);
        assert!(e.contains(name), "names the file: {e}");
        assert!(e.contains(expect), "expected '{expect}' in: {e}");
    }
    assert!(
        !dir.join("out.ply").exists(),
        "nothing is written from a bad file"
    );
}

#[test]
fn bad_ply_files() {
    let dir = tempfile::tempdir().unwrap();
    let good = fs::read(real_ply(dir.path())).unwrap();
    let h = header_len(&good);
    let text = String::from_utf8_lossy(&good[..h]).to_string();

    refuse(
        dir.path(),
        "truncated.ply",
        &good[..good.len() / 2],
        "truncated",
    );
    refuse(
        dir.path(),
        "no_end_header.ply",
        &good[..h - 11],
        "bad PLY header",
    );
    refuse(
        dir.path(),
        "bad_magic.ply",
        &[b"plx\n".as_slice(), &good[4..]].concat(),
        "bad PLY header",
    );
    let wrong_type = text.replace("property float x", "property list uchar float x");
    refuse(
        dir.path(),
        "wrong_type.ply",
        &[wrong_type.as_bytes(), &good[h..]].concat(),
        "wrong property type",
    );
    let float_label = text.replace("property uchar label", "property float label");
    refuse(
        dir.path(),
        "float_label.ply",
        &[float_label.as_bytes(), &good[h..]].concat(),
        "wrong property type",
    );
    let mut nan = good.clone();
    nan[h + 8..h + 12].copy_from_slice(&f32::NAN.to_le_bytes());
    refuse(dir.path(), "nan.ply", &nan, "vertex 0: coordinate z is NaN");
    let mut inf = good.clone();
    inf[h..h + 4].copy_from_slice(&f32::NEG_INFINITY.to_le_bytes());
    refuse(dir.path(), "inf.ply", &inf, "coordinate x is -inf");
    let empty = text.replace("element vertex 124668", "element vertex 0");
    refuse(dir.path(), "empty.ply", empty.as_bytes(), "empty scene");
    let absurd = text.replace("element vertex 124668", "element vertex 1000000000000");
    refuse(
        dir.path(),
        "absurd.ply",
        &[absurd.as_bytes(), &good[h..]].concat(),
        "1000000000000",
    );
    let mut bad_label = good.clone();
    // Row: x y z remission (16 bytes), label, class.
    bad_label[h + 16] = 7;
    refuse(
        dir.path(),
        "bad_label.ply",
        &bad_label,
        "unknown label value 7",
    );
    refuse(dir.path(), "zero_bytes.ply", b"", "bad PLY header");
}

#[test]
fn bad_semantickitti_files() {
    let dir = tempfile::tempdir().unwrap();
    let seq = kitti_sequence();
    let scan = fs::read(seq.join("velodyne/000000.bin")).unwrap();
    let labels = fs::read(seq.join("labels/000000.label")).unwrap();

    refuse(
        dir.path(),
        "truncated.bin",
        &scan[..scan.len() - 3],
        "truncated",
    );
    refuse(dir.path(), "empty.bin", b"", "empty scene");
    let mut nan = scan.clone();
    nan[16 * 10..16 * 10 + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    refuse(dir.path(), "nan.bin", &nan, "point 10: coordinates (NaN");

    // Labels beside the scan: too few of them, then an id SemanticKITTI lacks.
    let layout = dir.path().join("seq");
    fs::create_dir_all(layout.join("velodyne")).unwrap();
    fs::create_dir_all(layout.join("labels")).unwrap();
    let bin = layout.join("velodyne/000000.bin");
    fs::write(&bin, &scan).unwrap();
    fs::write(
        layout.join("labels/000000.label"),
        &labels[..labels.len() - 4],
    )
    .unwrap();
    let e = travlab_err(&["info", s(&bin)]);
    assert!(
        e.contains("000000.label")
            && e.contains("label length mismatch: 124667 labels for a scan of 124668 points"),
        "{e}"
    );
    let mut unknown = labels.clone();
    unknown[400..404].copy_from_slice(&3u32.to_le_bytes());
    fs::write(layout.join("labels/000000.label"), &unknown).unwrap();
    let e = travlab_err(&["info", s(&bin)]);
    assert!(
        e.contains("point 100: unknown SemanticKITTI class id 3"),
        "{e}"
    );
}

#[test]
fn a_scene_without_what_the_model_takes_is_one_line_even_with_backtraces_on() {
    use travlab_core::Scene;
    use travlab_core::io::ply::write_ply;
    let dir = tempfile::tempdir().unwrap();
    // The bundled model takes intensity; this scene has none.
    let scene = Scene::from_positions((0..200).map(|i| [i as f32 * 0.1, 0.0, 0.0]).collect());
    let mut bytes = Vec::new();
    write_ply(&scene, &[], &mut bytes).unwrap();
    let path = dir.path().join("xyz.ply");
    fs::write(&path, bytes).unwrap();
    let model = travlab_tests::repo_root().join("sample_scenes/model");
    let out = std::process::Command::new(travlab_tests::travlab_bin())
        .args([
            "infer",
            "--model",
            s(&model),
            "--out",
            s(&dir.path().join("p.ply")),
            s(&path),
        ])
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("takes intensity") && !stderr.contains("candle_core::"),
        "{stderr}"
    );
}
