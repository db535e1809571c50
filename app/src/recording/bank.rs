//! The proxy bank: its unit proxies projected to 3-D (PCA), how many points
//! of the logged scenes take each, and its health as scalars.

use anyhow::Result;
use rerun::{BarChart, Points3D, Radius, RecordingStream, Scalars};
use travlab_core::bank::health::{BankHealth, bank_health};
use travlab_core::projection::pca_3d;

use super::palette::{color, proxy_context};
use super::scene::Timing;
use crate::bank::{BankView, Occupancy};
use crate::colormap::proxy_color;

/// `bank/proxies` and `bank/occupancy`; the health with occupancy from
/// `occupancy`, for [`log_health`].
pub fn log_bank(
    rec: &RecordingStream,
    bank: &BankView,
    occupancy: &Occupancy,
    timing: Timing,
) -> Result<BankHealth> {
    let (k, dim) = (bank.per_class, bank.dim);
    let positions = pca_3d(&bank.unit, dim);
    let max = occupancy.counts.iter().copied().max().unwrap_or(0).max(1) as f32;
    // Area by members: an empty proxy is a dot, the fullest a ball.
    let radii = (0..2 * k).map(|i| {
        let c = occupancy.counts.get(i).copied().unwrap_or(0) as f32;
        Radius::new_scene_units(0.01 + 0.05 * (c / max).sqrt())
    });
    // Colours as well as class ids: the context names each proxy on hover.
    let points = Points3D::new(positions)
        .with_class_ids((0..2 * k).map(|i| i as u16))
        .with_colors((0..2 * k).map(|i| color(proxy_color(i, k))))
        .with_radii(radii);
    let chart = BarChart::new(occupancy.counts.as_slice());
    match timing {
        Timing::Timed => {
            rec.log("bank/proxies", &points)?;
            rec.log("bank/occupancy", &chart)?;
        }
        Timing::Static => {
            rec.log_static("bank/proxies", &points)?;
            rec.log_static("bank/occupancy", &chart)?;
        }
    }
    rec.log_static("bank/proxies", &proxy_context(k))?;
    Ok(bank_health(&bank.unit, k, dim, Some(&occupancy.counts)))
}

/// The health scalars at the stream's current time; `reinitialised`
/// where training re-initialised proxies.
pub fn log_health(
    rec: &RecordingStream,
    health: &BankHealth,
    reinitialised: Option<usize>,
) -> Result<()> {
    let occupied = |c: Option<usize>| c.unwrap_or(0) as f64;
    let scalars = [
        (
            "health/occupied/positive",
            occupied(health.positive.occupied),
        ),
        (
            "health/occupied/negative",
            occupied(health.negative.occupied),
        ),
        ("health/distinct/positive", health.positive.distinct as f64),
        ("health/distinct/negative", health.negative.distinct as f64),
        ("health/closest_cross_cosine", health.closest_cross_cosine),
        (
            "health/cross_pairs_above_0_9",
            health.cross_pairs_above_0_9 as f64,
        ),
    ];
    for (path, value) in scalars {
        rec.log(path, &Scalars::single(value))?;
    }
    if let Some(r) = reinitialised {
        rec.log("health/reinitialised", &Scalars::single(r as f64))?;
    }
    Ok(())
}
