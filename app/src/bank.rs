//! A model's proxy bank as plain data, and how many points took each
//! proxy: what the proxy inspector, `travlab inspect` and the recordings
//! read.

use anyhow::{Result, anyhow};
use travlab_core::infer::Prediction;
use travlab_core::train::Model;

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
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
