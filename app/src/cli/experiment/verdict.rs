//! The verdicts of `results.md`: `traverse` minus each other objective,
//! whether the regime is hard (`supervised` from the highest support ratio
//! to the lowest), which objective loses less as support shrinks, and the
//! budget curve, each with a paired 95 % bootstrap interval (paired by seed
//! and eval scene; scores pooled over the resampled pairs' points, as the
//! tables pool them).

use std::fmt::Write;

use travlab_core::bootstrap::{Interval, crossed_interval};
use travlab_core::metrics::Confusion;

use super::cells::runs_of;
use super::plan::{Plan, ratio_label};
use super::results::RunResult;

const RESAMPLES: usize = 4000;
const LEVEL: f64 = 0.95;

/// A pooled score of a set of counts.
type Score = fn(&Confusion) -> f64;

const SCORES: [(&str, Score); 2] = [("mIoU", Confusion::miou), ("TPE", Confusion::tpe)];

/// Several cells' runs on their common seeds, seed by seed, each with its
/// per-scene counts; `None` if fewer than two seeds are common or the runs
/// were scored on different scenes.
fn aligned(cells: &[Vec<&RunResult>]) -> Option<Vec<Vec<Vec<Confusion>>>> {
    let mut seeds: Vec<u64> = cells.first()?.iter().map(|r| r.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    seeds.retain(|s| cells.iter().all(|c| c.iter().any(|r| r.seed == *s)));
    if seeds.len() < 2 {
        return None;
    }
    let scenes = cells[0][0].per_scene.len();
    let out: Vec<Vec<Vec<Confusion>>> = cells
        .iter()
        .map(|c| {
            seeds
                .iter()
                .map(|s| {
                    c.iter()
                        .find(|r| r.seed == *s)
                        .expect("a common seed")
                        .per_scene
                        .clone()
                })
                .collect()
        })
        .collect();
    let same_scenes = out
        .iter()
        .flatten()
        .all(|p| p.len() == scenes && scenes > 0);
    same_scenes.then_some(out)
}

/// The counts of one cell over a resample's (seed, scene) pairs.
fn pooled(cell: &[Vec<Confusion>], seeds: &[usize], scenes: &[usize]) -> Confusion {
    let mut total = Confusion::default();
    for &s in seeds {
        for &e in scenes {
            total = total.merged(&cell[s][e]);
        }
    }
    total
}

/// The interval of `statistic` over the pooled scores of aligned cells.
fn interval(cells: &[Vec<Vec<Confusion>>], statistic: impl Fn(&[Confusion]) -> f64) -> Interval {
    let (seeds, scenes) = (cells[0].len(), cells[0][0].len());
    crossed_interval(seeds, scenes, RESAMPLES, LEVEL, 0x5eed, |s, e| {
        let pooled: Vec<Confusion> = cells.iter().map(|c| pooled(c, s, e)).collect();
        statistic(&pooled)
    })
}

/// A difference `a - b` of one score between two aligned cells.
pub fn difference(a: &[&RunResult], b: &[&RunResult], score: Score) -> Option<(usize, Interval)> {
    let cells = aligned(&[a.to_vec(), b.to_vec()])?;
    let seeds = cells[0].len();
    Some((seeds, interval(&cells, |p| score(&p[0]) - score(&p[1]))))
}

fn show(i: &Interval) -> String {
    format!("{:+.3} [{:+.3}, {:+.3}]", i.estimate, i.low, i.high)
}

/// "ahead", "behind" or "level" for `traverse` by an interval of its lead.
fn word(i: &Interval) -> &'static str {
    match (i.excludes_zero(), i.estimate > 0.0) {
        (true, true) => "ahead",
        (true, false) => "behind",
        (false, _) => "level",
    }
}

fn has_tpe(runs: &[&RunResult]) -> bool {
    !runs.is_empty() && runs.iter().all(|r| r.tpe.is_some())
}

pub fn section(md: &mut String, plan: &Plan, table1: &[RunResult], all: &[RunResult]) {
    let k = plan.config.proxy.per_class;
    let _ = writeln!(
        md,
        "\n## `traverse` against each objective\n\nThe difference of the pooled score, `traverse` minus the other, with its paired 95 % bootstrap interval ({RESAMPLES} resamples of seeds and eval scenes, drawn apart; the runs paired by seed and scored on the same scenes). The score is pooled over every point of the pairs, so it can differ a little from Table 1's mean over seeds. Resampling seeds and scenes apart counts their interaction twice, which widens the interval; with few seeds its seed part is coarse. An ordering is claimed only where the interval excludes zero; else the two are level.\n"
    );
    let _ = writeln!(
        md,
        "| support | against | seeds | mIoU | TPE | `traverse` is |"
    );
    let _ = writeln!(md, "|---:|---|---:|---:|---:|---|");
    for &ratio in &plan.ratios {
        let traverse = runs_of(table1, "traverse", ratio, Some(k));
        for o in plan.objectives.iter().filter(|o| o.name() != "traverse") {
            let other = runs_of(table1, o.name(), ratio, Some(k));
            let Some((seeds, miou)) = difference(&traverse, &other, Confusion::miou) else {
                continue;
            };
            let tpe = if has_tpe(&traverse) {
                difference(&traverse, &other, Confusion::tpe).map_or(String::new(), |d| show(&d.1))
            } else {
                "-".into()
            };
            let _ = writeln!(
                md,
                "| {} % | `{}` | {seeds} | {} | {tpe} | {} (mIoU) |",
                ratio_label(ratio),
                o.name(),
                show(&miou),
                word(&miou)
            );
        }
    }
    hardness(md, plan, table1);
    budget(md, plan, all);
}

/// Whether support matters: `supervised` from the highest ratio to the
/// lowest, and the relative loss of each objective against `supervised`'s.
fn hardness(md: &mut String, plan: &Plan, table1: &[RunResult]) {
    let k = plan.config.proxy.per_class;
    let (Some(&hi), Some(&lo)) = (plan.ratios.first(), plan.ratios.last()) else {
        return;
    };
    let cell = |o: &str, r: f64| runs_of(table1, o, r, Some(k));
    let _ = writeln!(
        md,
        "\n## What support costs: from {} % to {} %\n\nThe loss of each objective as support shrinks (higher minus lower ratio, in points of the score, and relative: the paper's `traverse` loses 4 % of its TPE, `supervised` 16 %), and `supervised`'s relative loss minus the other's (positive: the other loses less). The regime is hard where `supervised`'s loss is above zero with its interval.\n",
        ratio_label(hi),
        ratio_label(lo)
    );
    let _ = writeln!(
        md,
        "| objective | score | seeds | loss | relative loss | `supervised`'s relative loss minus this |"
    );
    let _ = writeln!(md, "|---|---|---:|---:|---:|---:|");
    let sup = [cell("supervised", hi), cell("supervised", lo)];
    for o in &plan.objectives {
        let cells = [cell(o.name(), hi), cell(o.name(), lo)];
        for (name, score) in SCORES {
            if name == "TPE" && !has_tpe(&cells[0]) {
                continue;
            }
            let Some(own) = aligned(&cells) else {
                continue;
            };
            let seeds = own[0].len();
            let loss = interval(&own, |p| score(&p[0]) - score(&p[1]));
            let relative = interval(&own, |p| relative_loss(score(&p[0]), score(&p[1])));
            let against = (o.name() != "supervised")
                .then(|| {
                    aligned(&[
                        sup[0].clone(),
                        sup[1].clone(),
                        cells[0].clone(),
                        cells[1].clone(),
                    ])
                })
                .flatten()
                .map_or("".into(), |c| {
                    let gap = interval(&c, |p| {
                        relative_loss(score(&p[0]), score(&p[1]))
                            - relative_loss(score(&p[2]), score(&p[3]))
                    });
                    show(&gap)
                });
            let _ = writeln!(
                md,
                "| `{}` | {name} | {seeds} | {} | {} | {against} |",
                o.name(),
                show(&loss),
                show(&relative)
            );
        }
    }
}

/// The share of `high` lost at `low` (0 where `high` is 0).
fn relative_loss(high: f64, low: f64) -> f64 {
    if high > 0.0 { 1.0 - low / high } else { 0.0 }
}

/// `traverse` minus `supervised` at the budget ratio, at each budget.
fn budget(md: &mut String, plan: &Plan, all: &[RunResult]) {
    let k = plan.config.proxy.per_class;
    let ratio = plan.budget_ratio;
    let _ = writeln!(
        md,
        "\n## Does the bank need time? `traverse` minus `supervised` at {} % against the budget\n",
        ratio_label(ratio)
    );
    let _ = writeln!(
        md,
        "| epochs | network steps `traverse` / `supervised` | seeds | mIoU | TPE | `traverse` is |"
    );
    let _ = writeln!(md, "|---:|---:|---:|---:|---:|---|");
    for (epochs, t, s) in budget_cells(plan, all, k, ratio) {
        let Some((seeds, miou)) = difference(&t, &s, Confusion::miou) else {
            continue;
        };
        let tpe = has_tpe(&t)
            .then(|| difference(&t, &s, Confusion::tpe))
            .flatten()
            .map_or("-".into(), |d| show(&d.1));
        let _ = writeln!(
            md,
            "| {epochs} | {} / {} | {seeds} | {} | {tpe} | {} (mIoU) |",
            t[0].network_steps,
            s[0].network_steps,
            show(&miou),
            word(&miou)
        );
    }
}

/// For each budget with runs, its epochs and the runs of `traverse` and
/// `supervised` at `ratio`.
pub fn budget_cells<'a>(
    plan: &Plan,
    all: &'a [RunResult],
    k: usize,
    ratio: f64,
) -> Vec<(usize, Vec<&'a RunResult>, Vec<&'a RunResult>)> {
    plan.budget_epochs
        .iter()
        .filter_map(|&epochs| {
            let of = |o: &str| -> Vec<&'a RunResult> {
                runs_of(all, o, ratio, Some(k))
                    .into_iter()
                    .filter(|r| {
                        r.epochs == epochs || (r.epochs == 0 && epochs == plan.config.epochs)
                    })
                    .collect()
            };
            let (t, s) = (of("traverse"), of("supervised"));
            (!t.is_empty() && !s.is_empty()).then_some((epochs, t, s))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run whose eval scenes each hold `n` points, `right` of them right.
    fn run(seed: u64, right: &[u64], n: u64) -> RunResult {
        let per_scene = right
            .iter()
            .map(|&r| Confusion {
                tp: r / 2,
                tn: r - r / 2,
                fp: (n - r) / 2,
                fn_: (n - r) - (n - r) / 2,
                fp_traversability: 0.0,
            })
            .collect();
        let mut out = super::super::results::tests::result("x");
        out.seed = seed;
        out.per_scene = per_scene;
        out
    }

    #[test]
    fn a_lead_on_every_seed_and_scene_is_ahead_and_a_tie_is_level() {
        let better: Vec<RunResult> = (0..5).map(|s| run(s, &[90, 92, 88, 91], 100)).collect();
        let worse: Vec<RunResult> = (0..5).map(|s| run(s, &[80, 81, 79, 80], 100)).collect();
        fn refs(v: &[RunResult]) -> Vec<&RunResult> {
            v.iter().collect()
        }
        let (seeds, d) = difference(&refs(&better), &refs(&worse), Confusion::miou).unwrap();
        assert_eq!(seeds, 5);
        assert!(d.low > 0.0 && word(&d) == "ahead", "{d:?}");
        let (_, same) = difference(&refs(&better), &refs(&better), Confusion::miou).unwrap();
        assert_eq!((same.low, same.high, word(&same)), (0.0, 0.0, "level"));
        // Seeds that only one side has are left out; one common seed is too few.
        assert!(difference(&refs(&better[..1]), &refs(&worse), Confusion::miou).is_none());
    }
}
