//! Where each objective's errors are: the share of each class's eval
//! points predicted wrong, pooled over a cell's seeds, so that a regime's
//! difficulty can be read by material (which classes support never shows,
//! which grow with it).

use std::collections::BTreeSet;
use std::fmt::Write;

use travlab_core::metrics::{ClassCounts, Confusion};

use super::cells::runs_of;
use super::plan::{Plan, ratio_label};
use super::results::RunResult;

/// The section, or nothing where no run kept counts by class.
pub fn section(md: &mut String, plan: &Plan, table1: &[RunResult]) {
    let classes: BTreeSet<u16> = table1
        .iter()
        .flat_map(|r| r.per_class.iter().map(|c| c.class))
        .collect();
    if classes.is_empty() {
        return;
    }
    let k = plan.config.proxy.per_class;
    let _ = writeln!(
        md,
        "\n## Where the errors are: the share of each class's points predicted wrong\n"
    );
    let _ = writeln!(
        md,
        "Pooled over the seeds of each cell (`runs`); the first row gives each class's points and the share of them that is traversable.\n"
    );
    let name = |id: u16| travlab_core::synth::class_name(id).unwrap_or("class");
    let _ = write!(md, "| objective | support | runs |");
    for &c in &classes {
        let _ = write!(md, " {} ({c}) |", name(c));
    }
    let _ = writeln!(md, "\n|---|---:|---:|{}", "---:|".repeat(classes.len()));
    let all: Vec<ClassCounts> = pooled(table1.iter().take(1));
    let _ = write!(md, "| points (positive) | | |");
    for &c in &classes {
        match all.iter().find(|x| x.class == c) {
            Some(x) => {
                let _ = write!(
                    md,
                    " {} ({:.0} %) |",
                    x.counts.points(),
                    100.0 * x.positive_share()
                );
            }
            None => md.push_str(" |"),
        }
    }
    let _ = writeln!(md);
    for o in &plan.objectives {
        for &ratio in &plan.ratios {
            let runs = runs_of(table1, o.name(), ratio, Some(k));
            if runs.iter().all(|r| r.per_class.is_empty()) {
                continue;
            }
            let counts = pooled(runs.iter().copied());
            let _ = write!(
                md,
                "| `{}` | {} % | {} |",
                o.name(),
                ratio_label(ratio),
                runs.len()
            );
            for &c in &classes {
                match counts.iter().find(|x| x.class == c) {
                    Some(x) => {
                        let _ = write!(md, " {:.1} % |", 100.0 * x.error());
                    }
                    None => md.push_str(" |"),
                }
            }
            let _ = writeln!(md);
        }
    }
}

/// The runs' counts by class, summed.
fn pooled<'a>(runs: impl Iterator<Item = &'a RunResult>) -> Vec<ClassCounts> {
    let mut out: Vec<ClassCounts> = Vec::new();
    for r in runs {
        for c in &r.per_class {
            match out.iter_mut().find(|x| x.class == c.class) {
                Some(x) => x.counts = x.counts.merged(&c.counts),
                None => out.push(ClassCounts {
                    class: c.class,
                    counts: Confusion::default().merged(&c.counts),
                }),
            }
        }
    }
    out.sort_by_key(|c| c.class);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use travlab_core::synth::Regime;
    use travlab_core::train::Protocol;

    fn run(objective: &str, seed: u64, wrong: u64) -> RunResult {
        let mut r = super::super::results::tests::result(&format!("{objective}-r1-k128-s{seed}"));
        r.objective = objective.into();
        r.support_ratio = 0.01;
        r.per_class = vec![ClassCounts {
            class: 5,
            counts: Confusion {
                tn: 10 - wrong,
                fp: wrong,
                ..Confusion::default()
            },
        }];
        r
    }

    #[test]
    fn errors_pool_the_seeds_of_a_cell() {
        let plan = Plan::full(Protocol::Paper, Regime::Hard);
        let runs = [run("supervised", 0, 1), run("supervised", 1, 3)];
        let mut md = String::new();
        section(&mut md, &plan, &runs);
        // 4 of 20 trunk points wrong over the two seeds.
        assert!(md.contains("| `supervised` | 1 % | 2 | 20.0 % |"), "{md}");
        assert!(md.contains("trunk (5)"), "{md}");
        let mut none = String::new();
        section(&mut none, &plan, &[]);
        assert!(none.is_empty());
    }
}
