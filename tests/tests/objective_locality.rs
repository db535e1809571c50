//! Which objective a run trains is told apart in one place,
//! `core/src/train/objective/`: elsewhere code asks the objective's family
//! (its head, its episode's terms, its epoch's end) and never compares,
//! matches or asks yes/no of an `Objective` (test modules left out: a test
//! may name the objective it checks).

use std::path::Path;

use travlab_tests::{repo_root, rust_sources};

/// The yes/no questions the objective answered before it had a home.
const RETIRED: [&str; 4] = [
    ".uses_bank()",
    ".is_fewshot()",
    ".uses_unlabeled()",
    ".reinitialises()",
];

/// Each line of `code` that decides on a variant of `Objective`.
fn decisions(code: &str) -> Vec<String> {
    let mut found = Vec::new();
    for (n, line) in code.lines().enumerate() {
        let line = line.split("//").next().unwrap_or("");
        let mut hit = RETIRED.iter().any(|r| line.contains(r))
            || (line.contains("matches!(") && line.contains("Objective::"));
        let mut rest = line;
        while let Some(at) = rest.find("Objective::") {
            let before = rest[..at].trim_end();
            let after = &rest[at + "Objective::".len()..];
            let variant_end = after
                .find(|c: char| !c.is_alphanumeric() && c != '_')
                .unwrap_or(after.len());
            let is_variant = after.starts_with(|c: char| c.is_ascii_uppercase());
            let next = after[variant_end..].trim_start();
            if is_variant
                && (before.ends_with("==")
                    || before.ends_with("!=")
                    || before.ends_with("let")
                    || next.starts_with("=>")
                    || next.starts_with('|')
                    || next.starts_with("=="))
            {
                hit = true;
            }
            rest = &after[variant_end..];
        }
        if hit {
            found.push(format!("{}: {}", n + 1, line.trim()));
        }
    }
    found
}

/// A file's code before its test module (`#[cfg(test)]` over a `mod`,
/// public or not).
fn code_of(text: &str) -> &str {
    let mut from = 0;
    while let Some(at) = text[from..].find("#[cfg(test)]") {
        let at = from + at;
        let next = text[at + "#[cfg(test)]".len()..].trim_start();
        let item =
            next.split_once(' ').map_or(
                next,
                |(first, rest)| {
                    if first.starts_with("pub") { rest } else { next }
                },
            );
        if item.starts_with("mod ") {
            return &text[..at];
        }
        from = at + 1;
    }
    text
}

#[test]
fn no_code_outside_the_objective_module_tells_objectives_apart() {
    let root = repo_root();
    let home = root.join("core/src/train/objective");
    let mut found = Vec::new();
    for src in ["core/src", "app/src", "web/src"] {
        for (path, text) in rust_sources(&root.join(src)) {
            if path.starts_with(&home) {
                continue;
            }
            for d in decisions(code_of(&text)) {
                let rel = path.strip_prefix(&root).unwrap_or(Path::new(""));
                found.push(format!("{}:{d}", rel.display()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "decisions on the objective outside core/src/train/objective/ (ask its family instead):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_reader_finds_a_planted_decision() {
    let planted = "fn f(o: Objective) -> bool {\n\
        let a = o == Objective::Traverse;\n\
        let b = match o { Objective::Mpti => 1, _ => 2 };\n\
        let c = matches!(o, Objective::Proxy | Objective::Traverse);\n\
        let d = o.is_fewshot();\n\
        // o == Objective::Supervised in a comment is no decision\n\
        let e = Objective::ALL.len();\n\
        let f = run(Objective::Traverse, 0.01);\n\
        a\n}";
    let found = decisions(planted);
    assert_eq!(found.len(), 4, "{found:?}");
    assert!(found[0].starts_with("2:"));
    for module in ["mod tests", "pub(super) mod tests"] {
        let tests = format!(
            "#[cfg(test)]\nuse x;\nfn f() {{}}\n#[cfg(test)]\n{module} {{ fn g(o: Objective) -> bool {{ o == Objective::Mpti }} }}"
        );
        assert!(code_of(&tests).contains("fn f()"), "{module}");
        assert!(decisions(code_of(&tests)).is_empty(), "{module}");
    }
}
