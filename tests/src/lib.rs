//! Helpers for the end-to-end tests: run the `travlab` binary as a user
//! does, and find the shared real scans.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `travlab` binary of this build (`cargo build -p travlab-app` first;
/// the README's test command does), or `$TRAVLAB_BIN`.
pub fn travlab_bin() -> PathBuf {
    if let Some(p) = std::env::var_os("TRAVLAB_BIN") {
        return PathBuf::from(p);
    }
    // The test executable lives in target/<profile>/deps/.
    let exe = std::env::current_exe().expect("test executable path");
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>");
    let bin = profile_dir.join(format!("travlab{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.is_file(),
        "{} is missing: run `cargo build -p travlab-app` before the end-to-end tests (tests/run.sh does)",
        bin.display()
    );
    bin
}

/// Runs `travlab ARGS...` and returns its output.
pub fn travlab(args: &[&str]) -> Output {
    Command::new(travlab_bin())
        .args(args)
        .output()
        .expect("travlab runs")
}

/// Runs `travlab ARGS...`, asserting success; returns stdout.
pub fn travlab_ok(args: &[&str]) -> String {
    let out = travlab(args);
    assert!(
        out.status.success(),
        "travlab {args:?} failed: {}\n{}",
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8(out.stdout).expect("utf-8 output")
}

/// Runs `travlab ARGS...`, asserting a clean failure: non-zero exit, one
/// line on stderr, no panic. Returns that line.
pub fn travlab_err(args: &[&str]) -> String {
    let out = travlab(args);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(
        !out.status.success(),
        "travlab {args:?} should fail; stdout: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(
        out.status.code(),
        Some(1),
        "travlab {args:?} exit code (101 is a panic): {stderr}"
    );
    assert!(
        !stderr.contains("panicked"),
        "travlab {args:?} panicked: {stderr}"
    );
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "travlab {args:?}: not one line: {stderr}"
    );
    stderr.trim_end().to_string()
}

/// The repository root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("repo root")
        .to_path_buf()
}

/// `../shared/real_scans/semantickitti/sequences/00` beside the repository
/// (or `$TRAVLAB_REAL_SCANS`).
pub fn kitti_sequence() -> PathBuf {
    if let Some(p) = std::env::var_os("TRAVLAB_REAL_SCANS") {
        return PathBuf::from(p).join("semantickitti/sequences/00");
    }
    let root = repo_root();
    let shared = root
        .parent()
        .expect("parent of repo")
        .join("shared/real_scans/semantickitti/sequences/00");
    assert!(
        shared.is_dir(),
        "real scans not found at {}",
        shared.display()
    );
    shared
}

/// Path as &str for command lines.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// `travlab synth --out OUT --seed SEED --points POINTS --query 2 --support 1
/// --eval 1`: a small scene set, made as a user makes one.
pub fn synth_small_set(out: &Path, seed: u64, points: usize) {
    let (seed, points) = (seed.to_string(), points.to_string());
    travlab_ok(&[
        "synth",
        "--out",
        s(out),
        "--seed",
        &seed,
        "--points",
        &points,
        "--query",
        "2",
        "--support",
        "1",
        "--eval",
        "1",
    ]);
}

/// The `uchar` vertex property `name` of a binary little-endian PLY whose
/// vertex properties are all scalars (as travlab writes them).
pub fn ply_u8_column(path: &Path, name: &str) -> Vec<u8> {
    let bytes = std::fs::read(path).expect("a PLY file");
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .expect("a PLY header")
        + 11;
    let header = String::from_utf8_lossy(&bytes[..end]);
    assert!(header.contains("binary_little_endian"), "{header}");
    let (mut rows, mut stride, mut at) = (0usize, 0usize, None);
    for line in header.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["element", "vertex", n] => rows = n.parse().expect("a count"),
            ["property", ty, prop] => {
                if *prop == name {
                    assert_eq!(*ty, "uchar", "{name} is {ty}");
                    at = Some(stride);
                }
                stride += match *ty {
                    "char" | "uchar" | "int8" | "uint8" => 1,
                    "short" | "ushort" | "int16" | "uint16" => 2,
                    "int" | "uint" | "float" | "int32" | "uint32" | "float32" => 4,
                    "double" | "float64" => 8,
                    other => panic!("property type {other}"),
                };
            }
            _ => {}
        }
    }
    let at = at.unwrap_or_else(|| panic!("no property {name} in {}", path.display()));
    (0..rows).map(|r| bytes[end + r * stride + at]).collect()
}
