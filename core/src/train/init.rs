//! Seeded weight initialisation: candle draws initial weights from an
//! unseeded generator, so the trainer redraws every weight from its own.

use candle_core::{Result, Tensor};
use candle_nn::VarMap;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::gauss::gaussian;

/// Redraws the weights in `varmap` in name order: linear weights uniform
/// in +-1/sqrt(fan_in) (candle's default), biases 0, proxies standard
/// normal; batch-norm parameters and statistics keep their constants.
pub fn seeded_init(varmap: &VarMap, rng: &mut ChaCha8Rng) -> Result<()> {
    let data = varmap.data().lock().expect("varmap lock");
    let mut names: Vec<&String> = data.keys().collect();
    names.sort();
    for name in names {
        let var = &data[name];
        let shape = var.shape().clone();
        let n = shape.elem_count();
        let values: Option<Vec<f32>> = if name.ends_with("proxies") {
            Some((0..n).map(|_| gaussian(rng)).collect())
        } else if name.contains(".norm.") {
            None
        } else if name.ends_with("weight") {
            let fan_in = shape.dims().last().copied().unwrap_or(1).max(1);
            let bound = 1.0 / (fan_in as f32).sqrt();
            Some((0..n).map(|_| rng.random_range(-bound..bound)).collect())
        } else if name.ends_with("bias") {
            Some(vec![0.0; n])
        } else {
            None
        };
        if let Some(v) = values {
            var.set(&Tensor::from_vec(v, shape, var.device())?.to_dtype(var.dtype())?)?;
        }
    }
    Ok(())
}
