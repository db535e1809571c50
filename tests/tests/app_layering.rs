//! travlab-app's files and modules import one another one way only: read
//! from the sources (paths through `crate::`, `super::` and `self::`, one
//! level of braces expanded, and a `mod.rs` naming its own children;
//! comments and test modules left out). Inside the GUI, its rooms
//! (`gui/workspace`, `gui/view`, ...) import in one order.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use travlab_tests::{repo_root, rust_sources};

/// Each source file's module path (`gui::app`; `gui` for `gui/mod.rs`;
/// empty for `lib.rs`) with its code, tests and comments cut.
fn sources(src: &Path) -> BTreeMap<String, String> {
    let mut files = BTreeMap::new();
    for (path, text) in rust_sources(src) {
        let rel = path.strip_prefix(src).unwrap().with_extension("");
        let mut parts: Vec<String> = rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        if parts.last().is_some_and(|p| p == "mod") {
            parts.pop();
        }
        if parts == ["lib"] || parts == ["main"] {
            parts.clear();
        }
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        let code: String = code
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        files.insert(parts.join("::"), code);
    }
    files
}

fn ident(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':'))
        .unwrap_or(s.len());
    s[..end].trim_end_matches(':')
}

/// The paths `code` names from `root` (`crate`, `super`, `self`, or a
/// child's name), one level of braces expanded.
fn paths_after(code: &str, root: &str) -> Vec<String> {
    let mut out = Vec::new();
    let needle = format!("{root}::");
    for (i, _) in code.match_indices(&needle) {
        let before = code[..i].chars().next_back();
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':') {
            continue; // a longer name, or a path that does not start here
        }
        let rest = &code[i + needle.len()..];
        let (head, rest) = match rest.find('{') {
            Some(b)
                if !rest[..b]
                    .contains(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':')) =>
            {
                (&rest[..b], Some(&rest[b + 1..]))
            }
            _ => (ident(rest), None),
        };
        match rest {
            Some(group) => {
                let inner = group.split('}').next().unwrap_or("");
                for item in inner.split(',') {
                    let item = ident(item.trim());
                    if !item.is_empty() {
                        out.push(format!("{head}{item}"));
                    }
                }
                if inner.is_empty() {
                    out.push(head.trim_end_matches(':').to_string());
                }
            }
            None if !head.is_empty() => out.push(head.to_string()),
            None => {}
        }
    }
    out
}

/// Edges between file modules.
fn file_graph(files: &BTreeMap<String, String>) -> BTreeMap<String, BTreeSet<String>> {
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (module, code) in files {
        let here: Vec<&str> = if module.is_empty() {
            vec![]
        } else {
            module.split("::").collect()
        };
        let deps = graph.entry(module.clone()).or_default();
        let mut named: Vec<(Vec<&str>, String)> = Vec::new();
        for root in ["crate", "super", "self"] {
            let base: Vec<&str> = match root {
                "crate" => vec![],
                "super" => here[..here.len().saturating_sub(1)].to_vec(),
                _ => here.clone(),
            };
            for p in paths_after(code, root) {
                named.push((base.clone(), p));
            }
        }
        // A module naming its own children (`pub use child::X`).
        let prefix = if module.is_empty() {
            String::new()
        } else {
            format!("{module}::")
        };
        for child in files
            .keys()
            .filter_map(|k| k.strip_prefix(&prefix))
            .filter(|c| !c.is_empty() && !c.contains("::"))
        {
            for p in paths_after(code, child) {
                named.push((here.clone(), format!("{child}::{p}")));
            }
        }
        for (base, path) in named {
            let parts: Vec<&str> = base.iter().copied().chain(path.split("::")).collect();
            for k in (1..=parts.len()).rev() {
                let candidate = parts[..k].join("::");
                if files.contains_key(&candidate) {
                    if candidate != *module {
                        deps.insert(candidate);
                    }
                    break;
                }
            }
        }
    }
    graph
}

/// The groups of two or more nodes that reach one another.
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> BTreeSet<BTreeSet<String>> {
    let reach = |from: &str| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.to_string()];
        while let Some(m) = stack.pop() {
            for next in graph.get(&m).into_iter().flatten() {
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<&String, BTreeSet<String>> =
        graph.keys().map(|m| (m, reach(m))).collect();
    graph
        .keys()
        .filter(|m| reached[m].contains(*m))
        .map(|m| {
            reached[m]
                .iter()
                .filter(|o| reached.get(o).is_some_and(|r| r.contains(m)))
                .cloned()
                .collect::<BTreeSet<String>>()
        })
        .filter(|g| g.len() > 1)
        .collect()
}

fn modules_of(graph: &BTreeMap<String, BTreeSet<String>>) -> BTreeMap<String, BTreeSet<String>> {
    let top = |m: &str| m.split("::").next().unwrap_or("").to_string();
    let mut merged: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, deps) in graph.iter().filter(|(m, _)| !m.is_empty()) {
        let entry = merged.entry(top(m)).or_default();
        entry.extend(
            deps.iter()
                .map(|d| top(d))
                .filter(|d| !d.is_empty() && *d != top(m)),
        );
    }
    merged
}

#[test]
fn app_modules_import_one_another_without_a_cycle() {
    let graph = file_graph(&sources(&repo_root().join("app/src")));
    assert!(
        graph["gui::view::legend"].contains("colormap")
            && graph["cli::train"].contains("training::folder"),
        "the graph was read: {graph:?}"
    );
    let modules = modules_of(&graph);
    assert!(modules["cli"].contains("gui"), "{modules:?}");
    assert_eq!(
        cycles(&modules),
        BTreeSet::new(),
        "import cycles between app modules"
    );
}

#[test]
fn app_files_import_one_another_without_a_cycle() {
    let graph = file_graph(&sources(&repo_root().join("app/src")));
    assert_eq!(
        cycles(&graph),
        BTreeSet::new(),
        "import cycles between app files"
    );
}

#[test]
fn only_the_platform_module_names_a_target() {
    let files = sources(&repo_root().join("app/src"));
    let naming: Vec<&String> = files
        .iter()
        .filter(|(m, code)| {
            m.starts_with("gui") && !m.starts_with("gui::platform") && code.contains("target_arch")
        })
        .map(|(m, _)| m)
        .collect();
    assert!(
        naming.is_empty(),
        "GUI files outside gui/platform/ that name a target: {naming:?}"
    );
    assert!(
        files["gui::platform"].contains("target_arch"),
        "the check reads the platform module"
    );
}

#[test]
fn no_panel_names_the_shell() {
    let files = sources(&repo_root().join("app/src"));
    let panels: Vec<&String> = files
        .keys()
        .filter(|m| m.starts_with("gui::panels"))
        .collect();
    assert!(panels.len() >= 4, "the panels were read: {panels:?}");
    let naming: Vec<&&String> = panels
        .iter()
        .filter(|m| files[**m].contains("TravlabApp") || files[**m].contains("gui::app"))
        .collect();
    assert!(naming.is_empty(), "panels that name the shell: {naming:?}");
}

/// Where the shell's code touches a panel other than to read it or tell
/// it news (`panels.hear(...)`): an assignment, a `&mut` borrow (outside
/// `with_panel`'s `|a| &mut a.panels.x`), or a call that is not a panel's
/// `&self` method or a reading call on one of its fields.
fn panel_writes(code: &str, reading_methods: &BTreeSet<String>) -> Vec<String> {
    const READING_CALLS: [&str; 8] = [
        "as_ref", "clone", "len", "is_some", "is_none", "is_empty", "iter", "name",
    ];
    let mut out = Vec::new();
    for (at, _) in code.match_indices(".panels.") {
        let before = &code[..at];
        let rest = &code[at + ".panels.".len()..];
        let mut chain = Vec::new();
        let mut tail = rest;
        loop {
            let id = ident(tail);
            if id.is_empty() {
                break;
            }
            chain.push(id);
            tail = &tail[id.len()..];
            match tail.strip_prefix('.') {
                Some(t) if !ident(t).is_empty() => tail = t,
                _ => break,
            }
        }
        let line = rest.lines().next().unwrap_or("").trim();
        let next = tail.trim_start();
        let borrowed = before.trim_end().ends_with("&mut self")
            || (before.trim_end().ends_with("&mut a")
                && !before.trim_end().ends_with("|a| &mut a"));
        let assigned = (next.starts_with('=') && !next.starts_with("=="))
            || ["+=", "-=", "*=", "|=", "&="]
                .iter()
                .any(|op| next.starts_with(op));
        let called = next.starts_with('(');
        let fine_call = match chain.as_slice() {
            ["hear"] => true,
            [_, method] => reading_methods.contains(*method),
            [_, _, .., call] => READING_CALLS.contains(call),
            _ => false,
        };
        if borrowed || assigned || (called && !fine_call) {
            out.push(format!("panels.{line}"));
        }
    }
    out
}

/// The panels' methods that take `&self`.
fn reading_methods(files: &BTreeMap<String, String>) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (_, code) in files.iter().filter(|(m, _)| m.starts_with("gui::panels")) {
        for (at, _) in code.match_indices("fn ") {
            let name = ident(&code[at + 3..]);
            let sig = &code[at + 3 + name.len()..];
            let args = sig.trim_start_matches(|c| c != '(');
            if args
                .trim_start_matches('(')
                .trim_start()
                .starts_with("&self")
            {
                out.insert(name.to_string());
            }
        }
    }
    out
}

#[test]
fn the_shell_writes_no_panel_field() {
    let files = sources(&repo_root().join("app/src"));
    let reading = reading_methods(&files);
    assert!(
        reading.contains("wants_page_scene"),
        "the panels' &self methods were read: {reading:?}"
    );
    let mut writes = Vec::new();
    for (m, code) in files.iter().filter(|(m, _)| m.starts_with("gui::shell")) {
        for w in panel_writes(code, &reading) {
            writes.push(format!("{m}: {w}"));
        }
    }
    assert_eq!(
        writes,
        Vec::<String>::new(),
        "the shell tells panels news instead"
    );
    let planted = "self.panels.training.open = true;\n\
        let p = &mut self.panels.recovery;\n\
        self.panels.training.take_set(set);\n\
        self.panels.training.page_query.push(x);\n\
        self.panels.hear(PanelNews::TrainingStarted);\n\
        let n = self.panels.training.page_query.len();\n\
        if self.panels.training.wants_page_scene(r, &n) {}\n\
        self.with_panel(|a| &mut a.panels.toasts, |p, cx, out| p.show(cx, out));";
    assert_eq!(
        panel_writes(planted, &reading).len(),
        4,
        "the check sees planted writes: {:?}",
        panel_writes(planted, &reading)
    );
}

/// The GUI's rooms, lowest first: a room imports only rooms below it.
const GUI_ROOMS: [&str; 10] = [
    "workspace",
    "view",
    "platform",
    "jobs",
    "messages",
    "shortcuts",
    "command",
    "panels",
    "shell",
    "",
];

/// Each import from one GUI room into another that is not below it.
fn upward_imports(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let room = |m: &str| -> Option<usize> {
        let rest = m.strip_prefix("gui")?;
        let name = rest
            .strip_prefix("::")
            .map_or("", |r| r.split("::").next().unwrap_or(""));
        GUI_ROOMS.iter().position(|r| *r == name)
    };
    let mut out = Vec::new();
    for (m, deps) in graph {
        let Some(from) = room(m) else { continue };
        for d in deps {
            if let Some(to) = room(d)
                && to > from
            {
                out.push(format!("{m} -> {d}"));
            }
        }
    }
    out
}

#[test]
fn the_gui_rooms_import_one_way() {
    let graph = file_graph(&sources(&repo_root().join("app/src")));
    let rooms: BTreeSet<&str> = graph
        .keys()
        .filter_map(|m| m.strip_prefix("gui::"))
        .map(|m| m.split("::").next().unwrap_or(""))
        .collect();
    let named: BTreeSet<&str> = GUI_ROOMS
        .iter()
        .copied()
        .filter(|r| !r.is_empty())
        .collect();
    assert_eq!(rooms, named, "every GUI room has its place in GUI_ROOMS");
    assert_eq!(
        upward_imports(&graph),
        Vec::<String>::new(),
        "imports from a GUI room into one above it ({GUI_ROOMS:?}, lowest first)"
    );
    let planted: BTreeMap<String, BTreeSet<String>> = [(
        "gui::workspace::document".to_string(),
        BTreeSet::from(["gui::view::select".to_string()]),
    )]
    .into_iter()
    .collect();
    assert_eq!(
        upward_imports(&planted).len(),
        1,
        "the check sees a planted one"
    );
}

#[test]
fn the_reader_finds_a_planted_cycle() {
    let files: BTreeMap<String, String> = [
        ("", "pub mod a;\npub mod b;\npub use a::X;"),
        ("a", "use crate::b::{Y,\n    Z};\npub struct X;"),
        ("b", "use super::a::X;\npub struct Y;"),
        ("c", "use crate::{a, b};"),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    let graph = file_graph(&files);
    assert_eq!(graph["a"], BTreeSet::from(["b".to_string()]));
    assert_eq!(
        graph["c"],
        BTreeSet::from(["a".to_string(), "b".to_string()])
    );
    assert!(graph[""].contains("a"));
    let found = cycles(&graph);
    assert_eq!(found.len(), 1);
    assert!(found.iter().next().unwrap().contains("a"));
}
