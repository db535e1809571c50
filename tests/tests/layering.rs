//! travlab-core's top-level modules depend on one another one way only:
//! read from the sources (`crate::NAME` outside comments and test modules).

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

use travlab_tests::{repo_root, rust_sources};

/// The top-level module each source file belongs to, with the modules it names.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (path, text) in rust_sources(src) {
        let rel = path.strip_prefix(src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if top == "lib" {
            continue;
        }
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        let deps = graph.entry(top.clone()).or_default();
        for line in code.lines() {
            let line = line.split("//").next().unwrap_or("");
            for (i, _) in line.match_indices("crate::") {
                let rest = &line[i + "crate::".len()..];
                let names: Vec<&str> = match rest.strip_prefix('{') {
                    // `use crate::{a, b::c}` on one line.
                    Some(group) => group.split('}').next().unwrap_or("").split(',').collect(),
                    None => vec![rest],
                };
                for name in names {
                    let name: String = name
                        .trim()
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    if !name.is_empty() && name != top {
                        deps.insert(name);
                    }
                }
            }
        }
    }
    graph
}

fn reaches(graph: &BTreeMap<String, BTreeSet<String>>, from: &str, to: &str) -> bool {
    let mut seen = BTreeSet::new();
    let mut stack = vec![from.to_string()];
    while let Some(m) = stack.pop() {
        for next in graph.get(&m).into_iter().flatten() {
            if next == to {
                return true;
            }
            if seen.insert(next.clone()) {
                stack.push(next.clone());
            }
        }
    }
    false
}

#[test]
fn core_modules_import_one_another_without_a_cycle() {
    let graph = module_graph(&repo_root().join("core/src"));
    assert!(
        graph.contains_key("train") && graph["train"].contains("model"),
        "the graph was read: {graph:?}"
    );
    let cycles: Vec<String> = graph
        .iter()
        .flat_map(|(a, deps)| {
            deps.iter()
                .filter(|b| reaches(&graph, b, a))
                .map(move |b| format!("{a} -> {b} -> ... -> {a}"))
        })
        .collect();
    assert!(cycles.is_empty(), "import cycles in core: {cycles:#?}");
}

#[test]
fn core_names_no_ui_or_logging_crate() {
    let manifest = fs::read_to_string(repo_root().join("core/Cargo.toml")).unwrap();
    for banned in ["egui", "eframe", "rerun", "rfd"] {
        assert!(
            !manifest.contains(banned),
            "core depends on {banned}: core knows nothing of UI or Rerun"
        );
    }
}
