//! The bundled sample scenes: small, readable, and exactly what the
//! README's `travlab synth` command makes.

use std::fs;
use std::path::Path;

use serde_json::Value;
use travlab_tests::{repo_root, s, travlab_ok};

/// The command in README.md that made `sample_scenes/`.
const SAMPLE_ARGS: [&str; 10] = [
    "--seed",
    "1",
    "--points",
    "80000",
    "--query",
    "6",
    "--support",
    "2",
    "--eval",
    "2",
];

fn size_of(dir: &Path) -> u64 {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            if e.file_type().unwrap().is_dir() {
                size_of(&e.path())
            } else {
                e.metadata().unwrap().len()
            }
        })
        .sum()
}

#[test]
fn sample_scenes_are_small_and_complete() {
    let dir = repo_root().join("sample_scenes");
    let total = size_of(&dir);
    assert!(
        total <= 25_000_000,
        "sample_scenes/ is {total} bytes, over 25 MB"
    );
    let info: Value = serde_json::from_str(&travlab_ok(&["info", s(&dir), "--json"])).unwrap();
    assert_eq!(info["query"]["scenes"], 6);
    assert_eq!(info["support"]["scenes"], 2);
    assert_eq!(info["eval"]["scenes"], 2);
    assert!(info["support"]["positive"].as_u64().unwrap() > 1000);
    assert!(info["support"]["negative"].as_u64().unwrap() > 1000);
}

#[test]
fn sample_scenes_come_from_the_documented_command() {
    let readme = fs::read_to_string(repo_root().join("README.md")).unwrap();
    let documented = format!(
        "travlab synth --out sample_scenes {}",
        SAMPLE_ARGS.join(" ")
    );
    assert!(
        readme.contains(&documented),
        "README.md should give `{documented}`"
    );
    let tmp = tempfile::tempdir().unwrap();
    let mut args = vec!["synth", "--out", s(tmp.path())];
    args.extend(SAMPLE_ARGS);
    travlab_ok(&args);
    let bundled = repo_root().join("sample_scenes");
    for role in ["query", "support", "eval"] {
        for entry in fs::read_dir(tmp.path().join(role)).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap();
            let ours = fs::read(bundled.join(role).join(name)).unwrap();
            assert!(
                ours == fs::read(&path).unwrap(),
                "sample_scenes/{role}/{name:?} differs from what synth makes"
            );
        }
    }
}
