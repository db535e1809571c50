//! `results.md`: Table 1 (every objective at every support ratio) and
//! Table 2 (`traverse` over K) as mean and spread over seeds, each run with
//! its budget and bank health, and the paper's figures beside them.

use std::fmt::Write;

use super::cells::{Metric, cell, mean_sd, runs_of, table1_runs};
use super::plan::{Plan, ratio_label};
use super::results::RunResult;
use super::sets::RatioSets;
use super::{errors, verdict};

/// The paper's Dtrail figures (its Table 1): mIoU and TPE at 4, 2 and 1 %.
pub const PAPER_TABLE_1: [(&str, [f64; 3], [f64; 3]); 6] = [
    (
        "protonet",
        [0.8033, 0.7515, 0.5049],
        [0.7129, 0.5624, 0.3249],
    ),
    ("mpti", [0.6992, 0.6936, 0.6390], [0.6202, 0.5466, 0.4995]),
    (
        "supervised",
        [0.9238, 0.8857, 0.7779],
        [0.8896, 0.8447, 0.7345],
    ),
    ("proxy", [0.8864, 0.8529, 0.8461], [0.8434, 0.8121, 0.8164]),
    (
        "traverse-no-reinit",
        [0.8970, 0.8771, 0.7935],
        [0.8649, 0.8163, 0.7517],
    ),
    (
        "traverse",
        [0.9338, 0.9151, 0.9005],
        [0.9067, 0.8776, 0.8636],
    ),
];

fn health(r: &RunResult) -> String {
    match &r.bank {
        Some(b) => format!(
            "{} / {} | {} / {}",
            b.positive.distinct,
            b.negative.distinct,
            b.positive.occupied.map_or("-".into(), |o| o.to_string()),
            b.negative.occupied.map_or("-".into(), |o| o.to_string()),
        ),
        None => " | ".into(),
    }
}

pub fn markdown(plan: &Plan, sets: &[RatioSets], results: &[RunResult]) -> String {
    let k = plan.config.proxy.per_class;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# travlab experiment ({}, protocol `{}`, `{}` scenes)\n",
        plan.name,
        plan.protocol.name(),
        plan.regime.name()
    );
    let _ = writeln!(
        md,
        "Protocol `{}`: {}. Support ratio `|S| / |Q|` of {} query scenes: {}. Eval: {}. Mean ± standard deviation over the seeds of each cell ({}; {} for {} at {}); the network steps of each objective are in the table.\n",
        plan.protocol.name(),
        plan.protocol.summary(),
        sets.first().map_or(0, |s| s.query_scenes),
        sets.iter()
            .map(|s| format!("{} % ({} support)", ratio_label(s.ratio), s.support_scenes))
            .collect::<Vec<_>>()
            .join(", "),
        eval_size(results),
        plan.seeds.len(),
        plan.verdict_seeds.len(),
        plan.verdict_objectives
            .iter()
            .map(|o| format!("`{}`", o.name()))
            .collect::<Vec<_>>()
            .join(", "),
        plan.verdict_ratios
            .iter()
            .map(|r| format!("{} %", ratio_label(*r)))
            .collect::<Vec<_>>()
            .join(" and ")
    );
    let table1 = table1_runs(plan, results);
    let ratios = &plan.ratios;
    let header = |md: &mut String, what: &str, with_paper_tpe: bool| {
        let _ = write!(md, "| {what} |");
        for r in ratios {
            let _ = write!(md, " mIoU {} % |", ratio_label(*r));
        }
        for r in ratios {
            let _ = write!(md, " TPE {} % |", ratio_label(*r));
        }
        let mut columns = 2 * ratios.len();
        if with_paper_tpe {
            for r in ratios {
                let _ = write!(md, " TPE Eq. 6 {} % |", ratio_label(*r));
            }
            let _ = write!(md, " network steps |");
            columns += ratios.len() + 1;
        }
        let _ = writeln!(md);
        let _ = writeln!(md, "|---{}|", "|---:".repeat(columns));
    };
    let _ = writeln!(
        md,
        "## Table 1: objectives against support ratio (K = {k})\n"
    );
    let _ = writeln!(
        md,
        "TPE is the project's reading (DESIGN.md, decision 2); TPE Eq. 6 is the paper's formula read literally.\n"
    );
    header(&mut md, "objective", true);
    for o in &plan.objectives {
        let _ = write!(md, "| `{}` |", o.name());
        let cells: Vec<Vec<&RunResult>> = ratios
            .iter()
            .map(|&r| runs_of(&table1, o.name(), r, Some(k)))
            .collect();
        let metrics: [Metric; 3] = [|r| Some(r.miou), |r| r.tpe, |r| r.tpe_paper];
        for pick in metrics {
            for runs in &cells {
                let _ = write!(
                    md,
                    " {} |",
                    cell(&runs.iter().filter_map(|r| pick(r)).collect::<Vec<_>>())
                );
            }
        }
        let steps: Vec<usize> = cells.iter().flatten().map(|r| r.network_steps).collect();
        let _ = writeln!(
            md,
            " {} |",
            steps.first().map_or(String::new(), |s| s.to_string())
        );
    }
    let _ = writeln!(md, "\nThe paper (Dtrail, its Table 1):\n");
    header(&mut md, "objective", false);
    for (name, miou, tpe) in PAPER_TABLE_1 {
        let _ = write!(md, "| `{name}` |");
        for v in miou.iter().chain(&tpe) {
            let _ = write!(md, " {v:.4} |");
        }
        let _ = writeln!(md);
    }
    verdict::section(&mut md, plan, &table1, results);
    errors::section(&mut md, plan, &table1);
    let _ = writeln!(
        md,
        "\n## Table 2: `traverse` against K at {} %\n",
        ratio_label(plan.k_ratio)
    );
    let _ = writeln!(
        md,
        "| K | runs | mIoU | TPE | distinct pos / neg | occupied pos / neg |"
    );
    let _ = writeln!(md, "|---:|---:|---:|---:|---:|---:|");
    for &pk in &plan.proxy_counts {
        let runs = runs_of(&table1, "traverse", plan.k_ratio, Some(pk));
        let mean = |f: &dyn Fn(&RunResult) -> Option<f64>| {
            mean_sd(&runs.iter().filter_map(|r| f(r)).collect::<Vec<_>>())
                .map_or(String::new(), |(m, _)| format!("{m:.0}"))
        };
        let _ = writeln!(
            md,
            "| {pk} | {} | {} | {} | {} / {} | {} / {} |",
            runs.len(),
            cell(&runs.iter().map(|r| r.miou).collect::<Vec<_>>()),
            cell(&runs.iter().filter_map(|r| r.tpe).collect::<Vec<_>>()),
            mean(&|r| r.bank.map(|b| b.positive.distinct as f64)),
            mean(&|r| r.bank.map(|b| b.negative.distinct as f64)),
            mean(&|r| r.bank.and_then(|b| b.positive.occupied).map(|o| o as f64)),
            mean(&|r| r.bank.and_then(|b| b.negative.occupied).map(|o| o as f64)),
        );
    }
    let _ = writeln!(md, "\n## Every run\n");
    let _ = writeln!(
        md,
        "| run | support scenes | K | epochs | network steps | mIoU | TPE | TPE Eq. 6 | distinct pos / neg | occupied pos / neg | training s | all s |"
    );
    let _ = writeln!(
        md,
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    let three = |v: Option<f64>| v.map_or("".into(), |t| format!("{t:.3}"));
    for r in results {
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {} | {:.3} | {} | {} | {} | {} | {} |",
            r.run,
            r.support_scenes,
            r.proxies_per_class,
            r.epochs,
            r.network_steps,
            r.miou,
            three(r.tpe),
            three(r.tpe_paper),
            health(r),
            seconds(r, r.train_seconds),
            seconds(r, r.seconds)
        );
    }
    let total: f64 = results
        .iter()
        .map(|r| r.seconds + r.missing_seconds())
        .sum();
    let _ = writeln!(
        md,
        "\n{} runs, {:.1} hours of run time in all (one thread a run).",
        results.len(),
        total / 3600.0
    );
    md
}

/// "17 scenes, 1,020,000 points" from the runs' per-scene counts.
fn eval_size(results: &[RunResult]) -> String {
    match results.iter().find(|r| !r.per_scene.is_empty()) {
        Some(r) => format!(
            "{} scenes, {} points with ground truth",
            r.per_scene.len(),
            r.per_scene.iter().map(|c| c.points()).sum::<u64>()
        ),
        None => "the set's eval scenes".into(),
    }
}

/// A run's seconds; for a run resumed after an interruption, its training
/// scaled to all its epochs, marked `~`.
fn seconds(r: &RunResult, measured: f64) -> String {
    match r.missing_seconds() {
        m if m > 0.0 => format!("~{:.0}", measured + m),
        _ => format!("{measured:.0}"),
    }
}
