//! The experiment's PNG plots: mIoU and TPE against the support ratio (one
//! line an objective, a bar for the spread over seeds) and against K.

use std::path::Path;
use std::sync::Once;

use anyhow::{Result, anyhow};
use plotters::prelude::*;

use super::cells::{Metric, mean_sd, runs_of, table1_runs};
use super::plan::{Plan, ratio_label};
use super::results::RunResult;
use super::verdict::{budget_cells, difference};
use travlab_core::metrics::Confusion;

const FONT: &str = "sans-serif";

/// plotters draws text with a font it is given: egui's own.
fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// One curve: its name and (x, mean, sd) points.
type Series = (String, Vec<(f64, f64, f64)>);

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

fn chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
) -> Result<()> {
    let fail = |e: &dyn std::fmt::Display| anyhow!("{}: {e}", path.display());
    let points: Vec<&(f64, f64, f64)> = series.iter().flat_map(|s| &s.1).collect();
    let (lo, hi) = points.iter().fold((1.0f64, 0.0f64), |(lo, hi), p| {
        (lo.min(p.1 - p.2), hi.max(p.1 + p.2))
    });
    let (y0, y1) = if lo < hi {
        ((lo - 0.05).max(0.0), (hi + 0.05).min(1.0))
    } else {
        (0.0, 1.0)
    };
    let xs: Vec<f64> = points.iter().map(|p| p.0).collect();
    let (x0, x1) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let (x0, x1) = if x0 < x1 {
        (x0, x1)
    } else {
        (x0.min(1.0) * 0.5, x1.max(1.0) * 2.0)
    };
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, (FONT, 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64);
    let draw = |chart: &mut dyn FnMut(&Series, RGBColor) -> Result<()>| -> Result<()> {
        for (i, s) in series.iter().enumerate() {
            let (r, g, b) = Palette99::pick(i).to_rgba().rgb();
            chart(s, RGBColor(r, g, b))?;
        }
        Ok(())
    };
    if log_x {
        let mut chart = builder
            .build_cartesian_2d((x0 * 0.8..x1 * 1.25).log_scale(), y0..y1)
            .map_err(|e| fail(&e))?;
        mesh(&mut chart, x_label, y_label).map_err(|e| fail(&e))?;
        draw(&mut |s, c| plot_series(&mut chart, s, c).map_err(|e| fail(&e)))?;
        legend(&mut chart).map_err(|e| fail(&e))?;
    } else {
        let pad = (x1 - x0) * 0.1;
        let mut chart = builder
            .build_cartesian_2d(x0 - pad..x1 + pad, y0..y1)
            .map_err(|e| fail(&e))?;
        mesh(&mut chart, x_label, y_label).map_err(|e| fail(&e))?;
        draw(&mut |s, c| plot_series(&mut chart, s, c).map_err(|e| fail(&e)))?;
        legend(&mut chart).map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

fn plot_series<'a, DB, X>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    (name, points): &Series,
    color: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
{
    let style = ShapeStyle::from(&color).stroke_width(2);
    chart
        .draw_series(LineSeries::new(points.iter().map(|p| (p.0, p.1)), style))?
        .label(name.as_str())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    chart.draw_series(
        points
            .iter()
            .map(|p| Circle::new((p.0, p.1), 4, color.filled())),
    )?;
    // The spread over seeds: mean ± one standard deviation.
    chart.draw_series(points.iter().filter(|p| p.2 > 0.0).map(|p| {
        PathElement::new(
            vec![(p.0, p.1 - p.2), (p.0, p.1 + p.2)],
            color.stroke_width(1),
        )
    }))?;
    Ok(())
}

/// The grid and the axes' names.
fn mesh<'a, DB, X>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    x_label: &str,
    y_label: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, 16))
        .draw()
}

fn legend<'a, DB, X>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font((FONT, 16))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
}
