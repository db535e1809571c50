//! The proxy bank: its unit proxies projected to 3-D (PCA), how many points
//! of the logged scenes take each, and its health as scalars.

use anyhow::{Result, anyhow};
use rerun::{BarChart, Points3D, Radius, RecordingStream, Scalars};
use travlab_core::health::{BankHealth, bank_health};
use travlab_core::infer::Prediction;
use travlab_core::projection::pca_3d;
use travlab_core::train::Model;

use super::palette::{color, proxy_color, proxy_context};
use super::scene::Timing;

/// Points of the logged scenes that took each proxy as their most similar.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Occupancy {
    pub counts: Vec<u64>,
}

impl Occupancy {
    pub fn new(proxies: usize) -> Occupancy {
        Occupancy {
            counts: vec![0; proxies],
        }
    }

    pub fn add(&mut self, pred: &Prediction) {
        for &p in &pred.proxy {
            if let Some(c) = usize::try_from(p).ok().and_then(|p| self.counts.get_mut(p)) {
                *c += 1;
            }
        }
    }

    /// The occupancy of one prediction alone.
    pub fn of(pred: &Prediction, proxies: usize) -> Occupancy {
        let mut o = Occupancy::new(proxies);
        o.add(pred);
        o
    }
}

/// A model's unit proxies, as plain data (positive rows first).
#[derive(Clone, Debug, PartialEq)]
pub struct BankView {
    pub unit: Vec<f32>,
    pub per_class: usize,
    pub dim: usize,
}

impl BankView {
    /// `None` for a model without a bank (`supervised`).
    pub fn of(model: &Model) -> Result<Option<BankView>> {
        let Some(bank) = model.bank() else {
            return Ok(None);
        };
        let unit: Vec<f32> = bank
            .normalized()
            .and_then(|t| t.flatten_all()?.to_vec1())
            .map_err(|e| anyhow!("reading the proxy bank: {e}"))?;
        Ok(Some(BankView {
            unit,
            per_class: bank.config.per_class,
            dim: bank.config.dim,
        }))
    }

    pub fn proxies(&self) -> usize {
        2 * self.per_class
    }
}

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
