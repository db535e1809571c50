//! Where each objective's errors are: the share of each class id's eval
//! points predicted wrong, pooled over a cell's seeds, so that a regime's
//! difficulty can be read by material (which classes support never shows,
//! which grow with it).

use std::collections::BTreeSet;
use std::fmt::Write;

use travlab_core::metrics::ClassIdCounts;

use crate::cli::class_names::Ids;

use super::cells::runs_of;
use super::plan::{Plan, ratio_label};
use super::results::RunResult;

/// The section, or nothing where no run kept counts by class id.
pub fn section(md: &mut String, plan: &Plan, table1: &[RunResult]) {
    let with_counts: Vec<&RunResult> = table1
        .iter()
        .filter(|r| !r.by_class_id.is_empty())
        .collect();
    let Some(first) = with_counts.first() else {
        return;
    };
    let classes: BTreeSet<u16> = with_counts
        .iter()
        .flat_map(|r| r.by_class_id.iter().filter(|c| c.counts.points() > 0))
        .map(|c| c.class_id)
        .collect();
    // The generator's materials where it made the scenes; a given set's
    // ids are anyone's.
    let ids = match first.regime.as_str() {
        "given" => Ids::Unknown,
        _ => Ids::guess(classes.iter().copied(), false),
    };
    let k = plan.config.proxy.per_class;
    let _ = writeln!(
        md,
        "\n## Where the errors are: the share of each class id's points predicted wrong\n"
    );
    let _ = writeln!(
        md,
        "Pooled over the seeds of each cell (`runs`); the first row gives each class id's points with ground truth in the eval scenes and the share of them that is traversable.\n"
    );
    let _ = write!(md, "| objective | support | runs |");
    for &c in &classes {
        match ids.name(c) {
            Some(name) => {
                let _ = write!(md, " {name} ({c}) |");
            }
            None => {
                let _ = write!(md, " {c} |");
            }
        }
    }
    let _ = writeln!(md, "\n|---|---:|---:|{}", "---:|".repeat(classes.len()));
    // Every run is scored on the same eval scenes.
    let eval = pooled(&[*first]);
    let _ = write!(md, "| points (positive) | | |");
    for &c in &classes {
        let x = eval.iter().find(|x| x.class_id == c);
        let _ = match x {
            Some(x) => write!(
                md,
                " {} ({:.0} %) |",
                x.counts.points(),
                100.0 * x.positive_share()
            ),
            None => write!(md, " |"),
        };
    }
    let _ = writeln!(md);
    for o in &plan.objectives {
        for &ratio in &plan.ratios {
            let runs: Vec<&RunResult> = runs_of(table1, o.name(), ratio, Some(k))
                .into_iter()
                .filter(|r| !r.by_class_id.is_empty())
                .collect();
            if runs.is_empty() {
                continue;
            }
            let counts = pooled(&runs);
            let _ = write!(
                md,
                "| `{}` | {} % | {} |",
                o.name(),
                ratio_label(ratio),
                runs.len()
            );
            for &c in &classes {
                let x = counts
                    .iter()
                    .find(|x| x.class_id == c && x.counts.points() > 0);
                let _ = match x {
                    Some(x) => write!(md, " {:.1} % |", 100.0 * x.error()),
                    None => write!(md, " - |"),
                };
            }
            let _ = writeln!(md);
        }
    }
}

/// The runs' counts by class id, summed.
fn pooled(runs: &[&RunResult]) -> Vec<ClassIdCounts> {
    let mut out: Vec<ClassIdCounts> = Vec::new();
    for r in runs {
        for c in &r.by_class_id {
            match out.iter_mut().find(|x| x.class_id == c.class_id) {
                Some(x) => x.counts = x.counts.merged(&c.counts),
                None => out.push(*c),
            }
        }
    }
    out.sort_by_key(|c| c.class_id);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use travlab_core::metrics::Confusion;
    use travlab_core::synth::Regime;
    use travlab_core::train::Protocol;

    fn run(objective: &str, seed: u64, wrong: u64) -> RunResult {
        let mut r = super::super::results::tests::result(&format!("{objective}-r1-k128-s{seed}"));
        r.objective = objective.into();
        r.support_ratio = 0.01;
        r.regime = "hard".into();
        r.by_class_id = vec![ClassIdCounts {
            class_id: 5,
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
        // A given set's ids are not named as the generator's materials.
        let given: Vec<RunResult> = runs
            .iter()
            .cloned()
            .map(|mut r| {
                r.regime = "given".into();
                r
            })
            .collect();
        let mut md = String::new();
        section(&mut md, &plan, &given);
        assert!(md.contains("| runs | 5 |") && !md.contains("trunk"), "{md}");
    }
}
