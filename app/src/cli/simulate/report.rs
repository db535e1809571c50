//! The simulation's summary: strokes (and labelled points) each strategy
//! needs to reach mIoU 0.85 and 0.90, or, along a sequence, strokes a scan
//! needs to reach the target; `summary.md` and `simulate.png`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use travlab_core::io::{FormatError, write_atomic};

use super::state::{Record, all_records};
use crate::cli::chart::{Series, chart, register_font};
use crate::cli::experiment::cells::mean_sd;

/// The mIoU levels the summary reports strokes to.
pub const LEVELS: [f64; 2] = [0.85, 0.90];

/// Writes `summary.md` and `simulate.png` from every run under `out`;
/// returns the summary.
pub fn write(out: &Path, sequence: bool, target: f64, rounds: usize) -> Result<String> {
    // Runs of the other mode left in the folder are not averaged in.
    let records: Vec<Record> = all_records(out)?
        .into_iter()
        .filter(|r| r.scan.is_some() == sequence)
        .collect();
    let (text, series, x_label, y_label, title) = if sequence {
        let (text, series) = sequence_summary(&records, target, rounds);
        (
            text,
            series,
            "scan of the sequence (its rounds between one scan and the next)",
            "held-out mIoU of the scan at hand",
            format!(
                "each scan's held-out mIoU round by round, target {target:.2} (mean over seeds)"
            ),
        )
    } else {
        let (text, series) = together_summary(&records, rounds);
        (
            text,
            series,
            "strokes",
            "held-out mIoU",
            "held-out mIoU against strokes (mean over seeds)".to_string(),
        )
    };
    write_atomic(&out.join("summary.md"), |w| {
        w.write_all(text.as_bytes())
            .map_err(|e| FormatError::new(e.to_string()))
    })?;
    if series.iter().any(|s| !s.1.is_empty()) {
        register_font();
        chart(
            &out.join("simulate.png"),
            &title,
            x_label,
            y_label,
            &series,
            false,
        )?;
    }
    Ok(text)
}

/// A strategy's runs: each seed's records.
type Runs<'a> = (String, BTreeMap<u64, Vec<&'a Record>>);

/// Runs by strategy (in the order first seen).
fn by_run(records: &[Record]) -> Vec<Runs<'_>> {
    let mut out: Vec<Runs> = Vec::new();
    for r in records {
        let at = match out.iter().position(|(s, _)| *s == r.strategy) {
            Some(at) => at,
            None => {
                out.push((r.strategy.clone(), BTreeMap::new()));
                out.len() - 1
            }
        };
        out[at].1.entry(r.seed).or_default().push(r);
    }
    out
}

/// The first record at `level` or above.
fn first_at<'a>(run: &[&'a Record], level: f64) -> Option<&'a Record> {
    run.iter().copied().find(|r| r.miou >= level)
}

fn mean_text(values: &[f64], of: usize, digits: usize) -> String {
    match mean_sd(values) {
        None => format!("not reached (0 of {of})"),
        Some((m, sd)) if values.len() == of => format!("{m:.digits$} ± {sd:.digits$}"),
        Some((m, sd)) => format!("{m:.digits$} ± {sd:.digits$} ({} of {of})", values.len()),
    }
}

/// Every scan brushed together: strokes and labelled points to each level,
/// the first and last mIoU; the mean curve a strategy.
/// A run still short of `rounds` (cut off, or going on) is not counted;
/// the seeds column says how many there are.
pub fn together_summary(records: &[Record], rounds: usize) -> (String, Vec<Series>) {
    let mut text = String::from(
        "# Simulated annotator: strokes to reach a held-out mIoU\n\n\
         Mean ± sd over seeds; a run that never reaches a level is counted apart.\n\n\
         | strategy | seeds | mIoU, no strokes | strokes to 0.85 | labelled to 0.85 | strokes to 0.90 | labelled to 0.90 | last round: strokes, mIoU | wrong labels at the end |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    let mut series = Vec::new();
    for (strategy, mut runs) in by_run(records) {
        let all = runs.len();
        runs.retain(|_, r| r.len() > rounds);
        let n = runs.len();
        let seeds = match all - n {
            0 => n.to_string(),
            going => format!("{n} (+{going} not finished)"),
        };
        let first: Vec<f64> = runs
            .values()
            .filter_map(|r| r.first().map(|r| r.miou))
            .collect();
        let mut cells = Vec::new();
        for level in LEVELS {
            let hit: Vec<&Record> = runs.values().filter_map(|r| first_at(r, level)).collect();
            let strokes: Vec<f64> = hit.iter().map(|r| r.strokes as f64).collect();
            let labelled: Vec<f64> = hit.iter().map(|r| r.labelled as f64).collect();
            cells.push(mean_text(&strokes, n, 1));
            cells.push(mean_text(&labelled, n, 0));
        }
        let last: Vec<&Record> = runs.values().filter_map(|r| r.last().copied()).collect();
        let last_strokes: Vec<f64> = last.iter().map(|r| r.strokes as f64).collect();
        let last_miou: Vec<f64> = last.iter().map(|r| r.miou).collect();
        let wrong: Vec<f64> = last.iter().map(|r| r.wrong as f64).collect();
        let _ = writeln!(
            text,
            "| `{strategy}` | {seeds} | {} | {} | {}, {} | {} |",
            mean_text(&first, n, 3),
            cells.join(" | "),
            mean_text(&last_strokes, n, 1),
            mean_text(&last_miou, n, 3),
            mean_text(&wrong, n, 0),
        );
        // The curve: at each round, the mean strokes and mean mIoU.
        let rounds = runs.values().map(Vec::len).max().unwrap_or(0);
        let points = (0..rounds)
            .filter_map(|k| {
                let at: Vec<&Record> = runs.values().filter_map(|r| r.get(k).copied()).collect();
                let x = mean_sd(&at.iter().map(|r| r.strokes as f64).collect::<Vec<_>>())?.0;
                let (m, sd) = mean_sd(&at.iter().map(|r| r.miou).collect::<Vec<_>>())?;
                Some((x, m, sd))
            })
            .collect();
        series.push((strategy, points));
    }
    (text, series)
}

/// Along a sequence: the strokes each scan needs to reach the target, and
/// the mIoU the carried model gives it before any stroke. A scan a run is
/// still brushing (below the target, with rounds to go) is not counted.
/// The curve: each scan's held-out mIoU round by round, scan `j`'s rounds
/// spread over `[j + 1, j + 2)`, so that what the model carries into a
/// scan and what its strokes add both show.
pub fn sequence_summary(records: &[Record], target: f64, rounds: usize) -> (String, Vec<Series>) {
    let runs = by_run(records);
    let scans = records
        .iter()
        .filter_map(|r| r.scan)
        .max()
        .map_or(0, |m| m + 1);
    let mut text = format!(
        "# Simulated annotator along a sequence: strokes each scan needs to reach mIoU {target:.2}\n\n\
         Each cell: strokes (mean ± sd over seeds; runs that never reached it counted apart), \
         then the held-out mIoU of the model carried from the scans before, before any stroke, \
         and the best of the scan's rounds.\n\n| scan |"
    );
    for (s, _) in &runs {
        let _ = write!(text, " `{s}` |");
    }
    text.push_str("\n| ---: |");
    text.push_str(&" ---: |".repeat(runs.len()));
    text.push('\n');
    let mut series: Vec<Series> = runs.iter().map(|(s, _)| (s.clone(), Vec::new())).collect();
    for j in 0..scans {
        let _ = write!(text, "| {} |", j + 1);
        for (k, (_, by_seed)) in runs.iter().enumerate() {
            let of_scan: Vec<Vec<&Record>> = by_seed
                .values()
                .filter_map(|r| {
                    let later = r.iter().any(|r| r.scan > Some(j));
                    let of: Vec<&Record> =
                        r.iter().copied().filter(|r| r.scan == Some(j)).collect();
                    let done = later || of.len() > rounds || of.iter().any(|r| r.miou >= target);
                    (done && !of.is_empty()).then_some(of)
                })
                .collect();
            let strokes: Vec<f64> = of_scan
                .iter()
                .filter_map(|r| first_at(r, target).map(|r| r.strokes as f64))
                .collect();
            let start: Vec<f64> = of_scan.iter().map(|r| r[0].miou).collect();
            let best: Vec<f64> = of_scan
                .iter()
                .map(|r| r.iter().map(|r| r.miou).fold(0.0, f64::max))
                .collect();
            for round in 0..=rounds {
                let at: Vec<f64> = by_seed
                    .values()
                    .filter_map(|r| r.iter().find(|r| r.scan == Some(j) && r.round == round))
                    .map(|r| r.miou)
                    .collect();
                if let Some((m, sd)) = mean_sd(&at) {
                    let x = (j + 1) as f64 + round as f64 / (rounds + 1) as f64;
                    series[k].1.push((x, m, sd));
                }
            }
            if of_scan.is_empty() {
                text.push_str(" in progress |");
                continue;
            }
            let _ = write!(
                text,
                " {}, from {}, best {} |",
                mean_text(&strokes, of_scan.len(), 1),
                mean_text(&start, of_scan.len(), 3),
                mean_text(&best, of_scan.len(), 3),
            );
        }
        text.push('\n');
    }
    (text, series)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(seed: u64, scan: usize, round: usize, strokes: usize, miou: f64) -> Record {
        Record {
            strategy: "random".into(),
            seed,
            scan: Some(scan),
            round,
            strokes,
            labelled: 0,
            brushed: Default::default(),
            wrong: 0,
            miou,
            iou_positive: miou,
            iou_negative: miou,
            points: 10,
            seconds: 1.0,
        }
    }

    #[test]
    fn a_run_short_of_its_rounds_is_not_counted() {
        let together = |seed, round, strokes, miou| Record {
            scan: None,
            ..record(seed, 0, round, strokes, miou)
        };
        let records = vec![
            together(0, 0, 0, 0.8),
            together(0, 1, 4, 0.86),
            together(0, 2, 8, 0.91),
            // Seed 1 stopped after round 1.
            together(1, 0, 0, 0.8),
            together(1, 1, 4, 0.7),
        ];
        let (text, _) = together_summary(&records, 2);
        let row = text.lines().find(|l| l.starts_with("| `random`")).unwrap();
        assert!(row.contains("| 1 (+1 not finished) |"), "{row}");
        assert!(
            row.contains("| 4.0 ± "),
            "strokes to 0.85 from seed 0 alone: {row}"
        );
    }

    #[test]
    fn a_scan_still_being_brushed_is_not_counted() {
        let records = vec![
            // Seed 0: scan 0 reaches 0.9 after 2 strokes; scan 1 is at
            // round 1 of 3, still going.
            record(0, 0, 0, 0, 0.8),
            record(0, 0, 1, 2, 0.91),
            record(0, 1, 0, 0, 0.7),
            record(0, 1, 1, 2, 0.75),
            // Seed 1: scan 0 runs out of rounds below the target.
            record(1, 0, 0, 0, 0.8),
            record(1, 0, 1, 2, 0.82),
            record(1, 0, 2, 4, 0.84),
            record(1, 0, 3, 6, 0.85),
        ];
        let (text, _) = sequence_summary(&records, 0.9, 3);
        let rows: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("| 1 ") || l.starts_with("| 2 "))
            .collect();
        assert_eq!(rows.len(), 2, "{text}");
        assert!(rows[0].contains("(1 of 2)"), "{}", rows[0]);
        // Scan 2's only run is unfinished: nothing to count yet.
        assert!(rows[1].contains("in progress"), "{}", rows[1]);
        assert!(
            rows[0].contains("from 0.800 ± 0.000, best 0.880 ± 0.042"),
            "{}",
            rows[0]
        );
    }

    #[test]
    fn the_sequence_curve_has_each_scans_rounds_in_turn() {
        let records = vec![
            record(0, 0, 0, 0, 0.8),
            record(0, 0, 1, 2, 0.9),
            record(1, 0, 0, 0, 0.6),
            record(1, 0, 1, 2, 0.7),
            record(0, 1, 0, 0, 0.85),
        ];
        let (_, series) = sequence_summary(&records, 0.95, 1);
        let points = &series[0].1;
        let xs: Vec<f64> = points.iter().map(|p| p.0).collect();
        assert_eq!(xs, [1.0, 1.5, 2.0]);
        assert!((points[0].1 - 0.7).abs() < 1e-12 && (points[1].1 - 0.8).abs() < 1e-12);
        // Scan 2's round 0 has one seed: no spread.
        assert_eq!((points[2].1, points[2].2), (0.85, 0.0));
    }
}
