//! What the probes of a simulated round share (`fine_tune_probe`,
//! `norm_spread_probe`).

use travlab_core::Scene;
use travlab_core::infer::{Watch, predict_with};
use travlab_core::simulate::Scan;
use travlab_core::train::Model;

pub type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// `model`'s mIoU on `scan`'s held-out part of `scene`.
pub fn score(model: &Model, scene: &Scene, scan: &Scan) -> Result<f64> {
    let mut go = |_: usize, _: usize| true;
    let watch = Watch {
        embeddings: false,
        progress: &mut go,
    };
    let p = predict_with(model, &scene.positions_m, scene.intensity.as_deref(), watch)?
        .ok_or("cancelled")?;
    Ok(scan.score(&p).miou())
}
