//! The PNG charts of the command line's reports (plotters, egui's font):
//! one line a series of (x, mean, spread) points.

use std::path::Path;
use std::sync::Once;

use anyhow::{Result, anyhow};
use plotters::prelude::*;

pub const FONT: &str = "sans-serif";

/// plotters draws text with a font it is given: egui's own.
pub fn register_font() {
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
pub type Series = (String, Vec<(f64, f64, f64)>);

/// A line chart of `series` (a bar for each point's spread), the x axis
/// logarithmic when `log_x`.
pub fn chart(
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
pub fn mesh<'a, DB, X>(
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
