//! PLY round trips through both decoders, every encoding, and bad files.

use super::ply::{Column, ColumnData, read_ply, read_ply_generic, write_ply, write_ply_ascii};
use crate::scene::{Label, Scene};

fn sample_scene() -> Scene {
    let mut s = Scene::from_positions(vec![
        [0.5, -1.25, 2.0],
        [10.0, 20.0, -3.5],
        [-7.0, 0.0, 0.125],
    ]);
    s.intensity = Some(vec![0.1, 0.9, 0.5]);
    s.labels = vec![Label::Positive, Label::Negative, Label::Unlabeled];
    s.traversability = Some(vec![0.75, f32::NAN, 1.0]);
    s.class_ids = Some(vec![40, 50, 0]);
    s
}

fn binary(scene: &Scene) -> Vec<u8> {
    let mut out = Vec::new();
    write_ply(scene, &[], &mut out).unwrap();
    out
}

#[test]
fn binary_round_trip_through_both_decoders() {
    let s = sample_scene();
    let bytes = binary(&s);
    let (fast, info) = read_ply(&bytes).unwrap();
    assert!(info.fast_path && info.has_labels);
    assert_eq!(info.encoding, "binary_little_endian");
    assert_eq!(fast, s);
    let (slow, info) = read_ply_generic(&bytes).unwrap();
    assert!(!info.fast_path);
    assert_eq!(slow, s);
}

#[test]
fn ascii_reads_like_binary() {
    let s = sample_scene();
    let mut text = Vec::new();
    write_ply_ascii(&s, &mut text).unwrap();
    let (read, info) = read_ply(&text).unwrap();
    assert_eq!(info.encoding, "ascii");
    assert!(read.traversability.as_ref().unwrap()[1].is_nan());
    assert_eq!(read.labels, s.labels);
    assert_eq!(read.class_ids, s.class_ids);
    for (a, b) in read.positions_m.iter().zip(&s.positions_m) {
        for k in 0..3 {
            let world = read.origin_m[k] + a[k] as f64;
            assert!((world - b[k] as f64).abs() < 1e-6);
        }
    }
}

#[test]
fn big_endian_and_unknown_properties() {
    // x y z as double big-endian, an unknown int before them, a face list after.
    let mut bytes = b"ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty int id\nproperty double x\nproperty double y\nproperty double z\nproperty uchar label\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    for (id, p, l) in [
        (7i32, [500_000.25f64, 4_000_000.5, 100.0], 1u8),
        (8, [500_001.0, 4_000_001.0, 101.0], 2),
    ] {
        bytes.extend(id.to_be_bytes());
        for v in p {
            bytes.extend(v.to_be_bytes());
        }
        bytes.push(l);
    }
    bytes.extend([3u8]);
    for i in [0i32, 1, 0] {
        bytes.extend(i.to_be_bytes());
    }
    for read in [read_ply(&bytes), read_ply_generic(&bytes)] {
        let (s, info) = read.unwrap();
        assert_eq!(info.properties.len(), 5);
        // Georeferenced doubles keep their precision relative to the origin.
        assert_eq!(s.origin_m, [500_000.0, 4_000_001.0, 100.0]);
        assert_eq!(s.positions_m[0], [0.25, -0.5, 0.0]);
        assert_eq!(s.positions_m[1], [1.0, 0.0, 1.0]);
        assert_eq!(s.labels, vec![Label::Positive, Label::Negative]);
    }
    // Writing keeps world coordinates (as double).
    let (s, _) = read_ply(&bytes).unwrap();
    let (again, _) = read_ply(&binary(&s)).unwrap();
    assert_eq!(again, s);
}

#[test]
fn extra_columns_are_written() {
    let s = sample_scene();
    let pred = [1u8, 2, 1];
    let proxy = [0i32, 130, 5];
    let mut out = Vec::new();
    write_ply(
        &s,
        &[
            Column {
                name: "pred_label",
                data: ColumnData::U8(&pred),
            },
            Column {
                name: "pred_proxy",
                data: ColumnData::I32(&proxy),
            },
        ],
        &mut out,
    )
    .unwrap();
    let (read, info) = read_ply(&out).unwrap();
    assert_eq!(read, s);
    let names: Vec<&str> = info.properties.iter().map(|(n, _)| n.as_str()).collect();
    assert!(names.ends_with(&["pred_label", "pred_proxy"]));
    let short = [1u8];
    let err = write_ply(
        &s,
        &[Column {
            name: "pred_label",
            data: ColumnData::U8(&short),
        }],
        &mut Vec::new(),
    );
    assert!(err.unwrap_err().0.contains("1 entries for 3 points"));
}

fn err(bytes: &[u8]) -> String {
    let fast = read_ply(bytes).unwrap_err().0;
    let slow = read_ply_generic(bytes).unwrap_err().0;
    assert!(
        !fast.contains('\n') && !slow.contains('\n'),
        "one line: {fast} / {slow}"
    );
    fast
}

#[test]
fn bad_files_give_clear_errors() {
    let good = binary(&sample_scene());
    let header_end = good.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    assert!(err(&good[..good.len() - 5]).contains("truncated"));
    assert!(
        err(b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n")
            .contains("bad PLY header")
    );
    assert!(err(b"not a ply file\n").contains("bad PLY header"));
    assert!(err(b"").contains("bad PLY header"));
    let no_y = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float z\nend_header\n1 2\n";
    assert!(err(no_y).contains("no 'y'"));
    let int_x = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty int x\nproperty float y\nproperty float z\nend_header\n1 2 3\n";
    assert!(err(int_x).contains("wrong property type"));
    let float_label = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty float label\nend_header\n1 2 3 1\n";
    assert!(err(float_label).contains("wrong property type"));
    let list_x = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\nproperty float y\nproperty float z\nend_header\n1 1 2 3\n";
    assert!(err(list_x).contains("wrong property type"));
    // A property declared twice (found by fuzzing: the rows were read
    // with the width of the properties ply-rs kept, and a read overran).
    let twice = b"ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\nproperty ushort class\ncomment x\nproperty float x\nproperty float y\nproperty float z\nproperty uchar lab\nend_header\n1 2 3 1 0.\0\0AU\\\xc0\0\0\0\0@Y\0\0\0\0\0\0\x000\n";
    let e = err(twice);
    assert!(e.contains("property 'x' twice"), "{e}");
    assert!(read_ply_generic(twice).is_err());
    // The file the fuzzer found: it made the fast path index past a row.
    let found = include_bytes!("testdata/duplicate_property.ply");
    assert!(err(found).contains("twice"));
    assert!(read_ply_generic(found).is_err());
    // Another: an element before the vertices claims 11e9 rows, which
    // ply-rs's parser reserved memory for.
    let huge = include_bytes!("testdata/huge_other_element.ply");
    let e = err(huge);
    assert!(e.contains("truncated") && e.contains("rows of"), "{e}");
    // And one whose x and y are double and z float: the row decoder read
    // z as a double, past the row's end.
    let mixed = include_bytes!("testdata/mixed_axis_types.ply");
    assert!(err(mixed).contains("too far from the scene origin"));
    let scene = Scene::from_positions(vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
    let mut rows = b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty float z\nend_header\n".to_vec();
    for p in &scene.positions_m {
        rows.extend((p[0] as f64).to_le_bytes());
        rows.extend((p[1] as f64).to_le_bytes());
        rows.extend(p[2].to_le_bytes());
    }
    let (back, info) = read_ply(&rows).unwrap();
    assert!(info.fast_path);
    let absolute: Vec<[f64; 3]> = back
        .positions_m
        .iter()
        .map(|p| [0, 1, 2].map(|a| p[a] as f64 + back.origin_m[a]))
        .collect();
    assert_eq!(
        absolute,
        vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]],
        "mixed axis types read right"
    );
    let small = b"ply\nformat ascii 1.0\nelement face 1000\nproperty uchar n\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1\n1 2 3\n";
    assert!(err(small).contains("rows of 'face'"));
    let empty = b"ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    assert!(err(empty).contains("empty scene"));
    let absurd = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0";
    let e = err(absurd);
    assert!(e.contains("more than") || e.contains("truncated"), "{e}");
    let absurd_ascii = b"ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n";
    assert!(err(absurd_ascii).contains("truncated"));
    let mut nan = good.clone();
    nan[header_end..header_end + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    assert!(err(&nan).contains("vertex 0: coordinate x is NaN"));
    let mut inf = good.clone();
    inf[header_end + 4..header_end + 8].copy_from_slice(&f32::INFINITY.to_le_bytes());
    assert!(err(&inf).contains("coordinate y is inf"));
    let mut bad_label = good.clone();
    // Row layout: x y z intensity (16 bytes), then label.
    bad_label[header_end + 16] = 9;
    assert!(err(&bad_label).contains("unknown label value 9"));
    let mut bad_trav = good.clone();
    bad_trav[header_end + 17..header_end + 21].copy_from_slice(&1.5f32.to_le_bytes());
    assert!(err(&bad_trav).contains("outside [0, 1]"));
    let ascii_garbage = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 two 3\n";
    assert!(err(ascii_garbage).contains("vertex 0: 'two' for 'y' is not a number"));
    let short_ascii = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n4 5 6 7 8 9\n";
    assert!(err(short_ascii).contains("truncated"));
}

#[test]
fn coordinates_beyond_f32_range_are_refused() {
    // Found by fuzzing: a finite double that no f32 offset can hold.
    let mut bytes = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\nend_header\n".to_vec();
    bytes.extend(b"352000 5600000 100\n0 0 1e300\n");
    assert!(err(&bytes).contains("vertex 1: coordinate z 1e300 is too far from the scene origin"));
}

#[test]
fn parallel_file_writer_matches_the_stream_writer() {
    // More points than one encoding chunk, with an origin (double xyz).
    let n = 100_003;
    let mut s = Scene::from_positions(
        (0..n)
            .map(|i| [i as f32 * 0.01, (i % 97) as f32, -(i as f32)])
            .collect(),
    );
    s.origin_m = [352_000.0, 5_600_000.0, 100.0];
    s.labels = (0..n).map(|i| Label::ALL[i % 3]).collect();
    s.traversability = Some(
        (0..n)
            .map(|i| if i % 5 == 0 { f32::NAN } else { 0.5 })
            .collect(),
    );
    let mut streamed = Vec::new();
    write_ply(&s, &[], &mut streamed).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.ply");
    crate::io::write_atomic_file(&path, |f| super::ply::write_ply_file(&s, &[], f)).unwrap();
    assert!(std::fs::read(&path).unwrap() == streamed);
    let (back, _) = read_ply(&streamed).unwrap();
    assert_eq!(back, s);
}

#[test]
fn a_failed_atomic_write_leaves_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("keep.ply");
    std::fs::write(&path, b"old").unwrap();
    let err = crate::io::write_atomic(&path, |_| Err(super::FormatError::new("disk on fire")))
        .unwrap_err();
    assert!(err.to_string().contains("keep.ply") && err.to_string().contains("disk on fire"));
    assert_eq!(std::fs::read(&path).unwrap(), b"old");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary file is left"
    );
}
