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

/// `train --scenes SET --out MODEL --config CONFIG EXTRA...`, the arguments
/// of a `travlab train` run.
pub fn train_args<'a>(
    set: &'a Path,
    model: &'a Path,
    config: &'a Path,
    extra: &[&'a str],
) -> Vec<&'a str> {
    let mut args = vec![
        "train",
        "--scenes",
        s(set),
        "--out",
        s(model),
        "--config",
        s(config),
    ];
    args.extend(extra);
    args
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
    ply_column(path, name)
        .into_iter()
        .map(|v| v as u8)
        .collect()
}

/// The scalar vertex property `name` of a binary little-endian PLY whose
/// vertex properties are all scalars (as travlab writes them), as f64.
pub fn ply_column(path: &Path, name: &str) -> Vec<f64> {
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
                let ty = match *ty {
                    "int8" => "char",
                    "uint8" => "uchar",
                    "int16" => "short",
                    "uint16" => "ushort",
                    "int32" => "int",
                    "uint32" => "uint",
                    "float32" => "float",
                    "float64" => "double",
                    other => other,
                };
                if *prop == name {
                    at = Some((stride, ty));
                }
                stride += match ty {
                    "char" | "uchar" => 1,
                    "short" | "ushort" => 2,
                    "int" | "uint" | "float" => 4,
                    "double" => 8,
                    other => panic!("property type {other}"),
                };
            }
            _ => {}
        }
    }
    let (at, ty) = at.unwrap_or_else(|| panic!("no property {name} in {}", path.display()));
    (0..rows)
        .map(|r| {
            let b = &bytes[end + r * stride + at..];
            match ty {
                "char" => b[0] as i8 as f64,
                "uchar" => b[0] as f64,
                "short" => i16::from_le_bytes([b[0], b[1]]) as f64,
                "ushort" => u16::from_le_bytes([b[0], b[1]]) as f64,
                "int" => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                "uint" => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                "float" => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                _ => f64::from_le_bytes(b[..8].try_into().expect("8 bytes")),
            }
        })
        .collect()
}

/// The Python of the virtual environment `tests/install_rerun.sh` makes
/// (rerun-sdk of the rerun crate's version), or `$TRAVLAB_RERUN_PYTHON`.
pub fn rerun_python() -> PathBuf {
    venv_python("RERUN", "travlab-rerun-venv", "install_rerun.sh")
}

/// The Python of the virtual environment `tests/install_formats.sh` makes
/// (laspy, lazrs, pypcd4), or `$TRAVLAB_FORMATS_PYTHON`.
pub fn formats_python() -> PathBuf {
    venv_python("FORMATS", "travlab-formats-venv", "install_formats.sh")
}

/// `$TRAVLAB_{NAME}_PYTHON`, else `bin/python` of `$TRAVLAB_{NAME}_VENV` or
/// of `~/.cache/{folder}`, which `tests/{script}` makes.
fn venv_python(name: &str, folder: &str, script: &str) -> PathBuf {
    if let Some(p) = std::env::var_os(format!("TRAVLAB_{name}_PYTHON")) {
        return PathBuf::from(p);
    }
    let home = std::env::var_os("HOME").expect("HOME is set");
    let venv = std::env::var_os(format!("TRAVLAB_{name}_VENV"))
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(home).join(".cache").join(folder));
    let python = venv.join("bin/python");
    assert!(
        python.is_file(),
        "{} is missing: run `bash tests/{script}` (tests/run.sh does)",
        python.display()
    );
    python
}

/// A recording read back by the Rerun SDK (`tests/rrd_dump.py`): its chunks
/// as JSON, `recordings` and `blueprints`.
pub fn rrd_dump(rrd: &Path) -> serde_json::Value {
    let out = Command::new(rerun_python())
        .arg(repo_root().join("tests/rrd_dump.py"))
        .arg(rrd)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "reading {} failed: {}",
        rrd.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("rrd_dump.py prints JSON")
}

/// Every `.rs` file under `src`, with its text (the layering tests read
/// the sources).
pub fn rust_sources(src: &Path) -> Vec<(PathBuf, String)> {
    let mut files = Vec::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = std::fs::read_to_string(&path).unwrap();
                files.push((path, text));
            }
        }
    }
    files
}
