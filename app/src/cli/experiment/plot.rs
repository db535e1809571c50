//! The experiment's PNG plots: mIoU and TPE against the support ratio (one
//! line an objective, a bar for the spread over seeds) and against K.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::prelude::*;

use super::cells::{Metric, mean_sd, runs_of, table1_runs};
use super::plan::{Plan, ratio_label};
use super::results::RunResult;
use super::verdict::{budget_cells, difference};
use crate::cli::chart::{FONT, Series, chart, mesh, register_font};
use travlab_core::metrics::Confusion;

/// Writes the four plots into `out`; returns their names.
pub fn write_all(out: &Path, plan: &Plan, results: &[RunResult]) -> Result<String> {
    register_font();
    let k = plan.config.proxy.per_class;
    let table1 = table1_runs(plan, results);
    let mut names = Vec::new();
    let metrics: [(&str, &str, Metric); 2] = [
        ("miou", "mIoU", |r| Some(r.miou)),
        ("tpe", "TPE", |r| r.tpe),
    ];
    for (metric, label, pick) in metrics {
        // Against the ratio, one series an objective; x is the percentage.
        let by_ratio: Vec<Series> = plan
            .objectives
            .iter()
            .map(|o| {
                let points = plan
                    .ratios
                    .iter()
                    .filter_map(|&ratio| {
                        let values: Vec<f64> = runs_of(&table1, o.name(), ratio, Some(k))
                            .iter()
                            .filter_map(|r| pick(r))
                            .collect();
                        mean_sd(&values).map(|(m, sd)| (ratio * 100.0, m, sd))
                    })
                    .collect();
                (o.name().to_string(), points)
            })
            .collect();
        let name = format!("{metric}_vs_support_ratio.png");
        chart(
            &out.join(&name),
            &format!("{label} against support ratio"),
            "support ratio |S| / |Q| (%)",
            label,
            &by_ratio,
            false,
        )?;
        names.push(name);
        let by_k: Vec<Series> = vec![(
            "traverse".into(),
            plan.proxy_counts
                .iter()
                .filter_map(|&pk| {
                    let values: Vec<f64> = runs_of(&table1, "traverse", plan.k_ratio, Some(pk))
                        .iter()
                        .filter_map(|r| pick(r))
                        .collect();
                    mean_sd(&values).map(|(m, sd)| (pk as f64, m, sd))
                })
                .collect(),
        )];
        let name = format!("{metric}_vs_k.png");
        let title = format!(
            "traverse: {label} against K at {} %",
            ratio_label(plan.k_ratio)
        );
        chart(
            &out.join(&name),
            &title,
            "proxies per class K",
            label,
            &by_k,
            true,
        )?;
        names.push(name);
    }
    // The budget curve: traverse minus supervised, with its interval.
    let curve: Vec<(f64, f64, f64, f64)> = budget_cells(plan, results, k, plan.budget_ratio)
        .into_iter()
        .filter_map(|(_, t, s)| {
            let (_, d) = difference(&t, &s, Confusion::miou)?;
            Some((t[0].network_steps as f64, d.estimate, d.low, d.high))
        })
        .collect();
    if !curve.is_empty() {
        let name = "budget_traverse_minus_supervised.png".to_string();
        interval_chart(
            &out.join(&name),
            &format!(
                "traverse minus supervised, mIoU, at {} %, 95 % interval",
                ratio_label(plan.budget_ratio)
            ),
            "network steps of traverse",
            "mIoU difference",
            &curve,
        )?;
        names.push(name);
    }
    Ok(names.join(", "))
}

/// One curve of (x, estimate, low, high) with its intervals as bars and
/// zero marked, on a log x axis.
fn interval_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64, f64, f64)],
) -> Result<()> {
    let fail = |e: &dyn std::fmt::Display| anyhow!("{}: {e}", path.display());
    let (lo, hi) = points
        .iter()
        .fold((0.0f64, 0.0f64), |(lo, hi), p| (lo.min(p.2), hi.max(p.3)));
    let pad = ((hi - lo) * 0.1).max(0.01);
    let (x0, x1) = points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d((x0 * 0.7..x1 * 1.4).log_scale(), lo - pad..hi + pad)
        .map_err(|e| fail(&e))?;
    mesh(&mut chart, x_label, y_label).map_err(|e| fail(&e))?;
    chart
        .draw_series(LineSeries::new(
            [(x0 * 0.7, 0.0), (x1 * 1.4, 0.0)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| fail(&e))?;
    let color = Palette99::pick(0).to_rgba();
    let color = RGBColor(color.0, color.1, color.2);
    chart
        .draw_series(LineSeries::new(
            points.iter().map(|p| (p.0, p.1)),
            color.stroke_width(2),
        ))
        .map_err(|e| fail(&e))?;
    chart
        .draw_series(
            points
                .iter()
                .map(|p| Circle::new((p.0, p.1), 4, color.filled())),
        )
        .map_err(|e| fail(&e))?;
    chart
        .draw_series(
            points
                .iter()
                .map(|p| PathElement::new(vec![(p.0, p.2), (p.0, p.3)], color.stroke_width(2))),
        )
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}
