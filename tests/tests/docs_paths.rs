//! The docs name files that exist: every backticked path to a source,
//! script or doc file in the README and `app/docs/*.md` is the path (or
//! the tail of the path) of a file in the repository.

use std::fs;
use std::path::{Path, PathBuf};

use travlab_tests::repo_root;

const EXTENSIONS: [&str; 8] = ["rs", "md", "sh", "py", "toml", "js", "html", "json"];

/// Every file under `dir`, as `/`-joined paths from the repository root.
fn files(root: &Path, dir: &Path, out: &mut Vec<String>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || name == "target" || name == "node_modules" {
            continue;
        }
        if path.is_dir() {
            files(root, &path, out);
        } else if let Ok(rel) = path.strip_prefix(root) {
            out.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
}

/// The backticked words of `text` that look like a file's path.
fn named_paths(text: &str) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .filter(|w| !w.contains(char::is_whitespace) && !w.contains(['*', '{', '<', '$']))
        .filter(|w| {
            Path::new(w)
                .extension()
                .is_some_and(|e| EXTENSIONS.contains(&e.to_string_lossy().as_ref()))
        })
        // Names the user makes (`NAME.support.ply`, `model.json`,
        // `MODEL/model.json`) and build outputs (`target/...`) are not ours.
        .filter(|w| w.contains('/') || w.ends_with(".rs") || w.ends_with(".sh"))
        .filter(|w| {
            let first = w.split('/').next().unwrap_or_default();
            first != "target" && !(first.len() > 1 && first.chars().all(|c| c.is_ascii_uppercase()))
        })
        .map(|w| w.trim_start_matches("./").to_string())
        .collect()
}

fn exists(path: &str, all: &[String]) -> bool {
    all.iter()
        .any(|f| f == path || f.ends_with(&format!("/{path}")))
}

#[test]
fn every_file_the_docs_name_exists() {
    let root = repo_root();
    let mut all = Vec::new();
    files(&root, &root, &mut all);
    let mut docs: Vec<PathBuf> = vec![root.join("README.md")];
    docs.extend(
        fs::read_dir(root.join("app/docs"))
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "md")),
    );
    let mut missing = Vec::new();
    for doc in &docs {
        let text = fs::read_to_string(doc).unwrap();
        for path in named_paths(&text) {
            if !exists(&path, &all) {
                let doc = doc.strip_prefix(&root).unwrap().display().to_string();
                missing.push(format!("{doc}: `{path}`"));
            }
        }
    }
    missing.sort();
    missing.dedup();
    assert!(
        missing.is_empty(),
        "named in the docs, not in the repository:\n{}",
        missing.join("\n")
    );
}

#[test]
fn paths_are_found_in_backticks_only() {
    let text = "see `core/src/loss.rs` and `gui/view/renderer.rs`, not core/src/x.rs; `NAME.support.ply`, `a b.rs`, `OUT/model.json`, `target/x.json`";
    assert_eq!(
        named_paths(text),
        ["core/src/loss.rs", "gui/view/renderer.rs"]
    );
    let all = vec!["app/src/gui/view/renderer.rs".to_string()];
    assert!(exists("gui/view/renderer.rs", &all));
    assert!(!exists("gui/renderer.rs", &all));
    assert!(!exists("view/renderer", &all));
}
