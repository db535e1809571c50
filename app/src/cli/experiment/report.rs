//! `results.md`: Table 1 (every objective at every support ratio) and
//! Table 2 (`traverse` over K) as mean and spread over seeds, each run with
//! its budget and bank health, and the paper's figures beside them.

use std::fmt::Write;

use super::plan::{Protocol, ratio_label};
use super::results::RunResult;
use super::sets::RatioSets;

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

/// Mean and sample standard deviation.
pub fn mean_sd(values: &[f64]) -> Option<(f64, f64)> {
    if values.is_empty() {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = if values.len() > 1 {
        (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    Some((mean, sd))
}

fn cell(values: &[f64]) -> String {
    match mean_sd(values) {
        Some((m, sd)) if values.len() > 1 => format!("{m:.3} ± {sd:.3}"),
        Some((m, _)) => format!("{m:.3}"),
        None => "".into(),
    }
}

/// The runs of one cell.
pub fn runs_of<'a>(
    results: &'a [RunResult],
    objective: &str,
    ratio: f64,
    k: Option<usize>,
) -> Vec<&'a RunResult> {
    results
        .iter()
        .filter(|r| r.objective == objective && r.support_ratio == ratio)
        .filter(|r| k.is_none_or(|k| r.proxies_per_class == k || r.objective == "protonet"))
        .collect()
}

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

pub fn markdown(protocol: &Protocol, sets: &[RatioSets], results: &[RunResult]) -> String {
    let k = protocol.config.proxy.per_class;
    let mut md = String::new();
    let seeds = protocol.seeds.len();
    let _ = writeln!(md, "# travlab experiment ({})\n", protocol.name);
    let _ = writeln!(
        md,
        "Support ratio `|S| / |Q|` of {} query scenes: {}. Mean ± standard deviation over {seeds} seed(s); every objective trains its network the same steps (the bank's warm-up on top).\n",
        sets.first().map_or(0, |s| s.query_scenes),
        sets.iter()
            .map(|s| format!("{} % ({} support)", ratio_label(s.ratio), s.support_scenes))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let ratios = &protocol.ratios;
    let header = |md: &mut String, what: &str| {
        let _ = write!(md, "| {what} |");
        for r in ratios {
            let _ = write!(md, " mIoU {} % |", ratio_label(*r));
        }
        for r in ratios {
            let _ = write!(md, " TPE {} % |", ratio_label(*r));
        }
        let _ = writeln!(md, " network steps |");
        let _ = writeln!(md, "|---{}|", "|---:".repeat(2 * ratios.len() + 1));
    };
    let _ = writeln!(
        md,
        "## Table 1: objectives against support ratio (K = {k})\n"
    );
    header(&mut md, "objective");
    for o in &protocol.objectives {
        let _ = write!(md, "| `{}` |", o.name());
        let cells: Vec<Vec<&RunResult>> = ratios
            .iter()
            .map(|&r| runs_of(results, o.name(), r, Some(k)))
            .collect();
        for runs in &cells {
            let _ = write!(
                md,
                " {} |",
                cell(&runs.iter().map(|r| r.miou).collect::<Vec<_>>())
            );
        }
        for runs in &cells {
            let _ = write!(
                md,
                " {} |",
                cell(&runs.iter().filter_map(|r| r.tpe).collect::<Vec<_>>())
            );
        }
        let steps: Vec<usize> = cells.iter().flatten().map(|r| r.network_steps).collect();
        let _ = writeln!(
            md,
            " {} |",
            steps.first().map_or(String::new(), |s| s.to_string())
        );
    }
    let _ = writeln!(md, "\nThe paper (Dtrail, its Table 1):\n");
    header(&mut md, "objective");
    for (name, miou, tpe) in PAPER_TABLE_1 {
        let _ = write!(md, "| `{name}` |");
        for v in miou.iter().chain(&tpe) {
            let _ = write!(md, " {v:.4} |");
        }
        let _ = writeln!(md, " |");
    }
    let _ = writeln!(
        md,
        "\n## Table 2: `traverse` against K at {} %\n",
        ratio_label(protocol.k_ratio)
    );
    let _ = writeln!(
        md,
        "| K | runs | mIoU | TPE | distinct pos / neg | occupied pos / neg |"
    );
    let _ = writeln!(md, "|---:|---:|---:|---:|---:|---:|");
    for &pk in &protocol.proxy_counts {
        let runs = runs_of(results, "traverse", protocol.k_ratio, Some(pk));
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
        "| run | support scenes | K | network steps | mIoU | TPE | distinct pos / neg | occupied pos / neg | seconds |"
    );
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in results {
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {:.3} | {} | {} | {:.0} |",
            r.run,
            r.support_scenes,
            r.proxies_per_class,
            r.network_steps,
            r.miou,
            r.tpe.map_or("".into(), |t| format!("{t:.3}")),
            health(r),
            r.seconds
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_spread_by_hand() {
        let (m, sd) = mean_sd(&[0.7, 0.8, 0.9]).unwrap();
        assert!((m - 0.8).abs() < 1e-12 && (sd - 0.1).abs() < 1e-12);
        assert_eq!(mean_sd(&[0.5]), Some((0.5, 0.0)));
        assert_eq!(mean_sd(&[]), None);
        assert_eq!(cell(&[0.7, 0.8, 0.9]), "0.800 ± 0.100");
    }
}
