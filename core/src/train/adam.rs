//! Adam (Kingma & Ba) over named variables, with its moments exportable:
//! candle's own optimiser keeps them private, and an exact resume needs them.

use std::collections::HashMap;

use candle_core::backprop::GradStore;
use candle_core::{Result, Tensor, Var, bail};

const BETA1: f64 = 0.9;
const BETA2: f64 = 0.999;
const EPS: f64 = 1e-8;

/// Adam without weight decay; `learning_rate` is set by the schedule.
pub struct Adam {
    vars: Vec<(String, Var)>,
    first: Vec<Tensor>,
    second: Vec<Tensor>,
    /// Updates done (for the bias corrections).
    pub steps: u64,
    pub learning_rate: f64,
}

impl Adam {
    pub fn new(vars: Vec<(String, Var)>, learning_rate: f64) -> Result<Adam> {
        let zeros = |v: &Var| v.as_tensor().zeros_like();
        Ok(Adam {
            first: vars.iter().map(|(_, v)| zeros(v)).collect::<Result<_>>()?,
            second: vars.iter().map(|(_, v)| zeros(v)).collect::<Result<_>>()?,
            vars,
            steps: 0,
            learning_rate,
        })
    }

    /// The variables it updates, with their names.
    pub fn vars(&self) -> impl Iterator<Item = &(String, Var)> {
        self.vars.iter()
    }

    /// One update of every variable that has a gradient.
    pub fn step(&mut self, grads: &GradStore) -> Result<()> {
        self.steps += 1;
        let t = self.steps as i32;
        let correct1 = 1.0 - BETA1.powi(t);
        let correct2 = 1.0 - BETA2.powi(t);
        for (i, (_, var)) in self.vars.iter().enumerate() {
            let Some(g) = grads.get(var.as_tensor()) else {
                continue;
            };
            let m = ((&self.first[i] * BETA1)? + (g * (1.0 - BETA1))?)?;
            let v = ((&self.second[i] * BETA2)? + (g.sqr()? * (1.0 - BETA2))?)?;
            let update =
                ((&m / correct1)? / ((&v / correct2)?.sqrt()? + EPS)?)? * self.learning_rate;
            var.set(&(var.as_tensor() - update?)?)?;
            self.first[i] = m;
            self.second[i] = v;
        }
        Ok(())
    }

    /// Zeroes both moments of rows `rows` of variable `name` (a 2-D
    /// variable; rows of a re-initialised proxy start afresh).
    pub fn reset_rows(&mut self, name: &str, rows: &[usize]) -> Result<()> {
        let Some(i) = self.vars.iter().position(|(n, _)| n == name) else {
            bail!("no variable '{name}' to reset");
        };
        for moment in [&mut self.first[i], &mut self.second[i]] {
            let (n, d) = moment.dims2()?;
            let mut values = moment.flatten_all()?.to_vec1::<f32>()?;
            for &r in rows {
                if r < n {
                    values[r * d..(r + 1) * d].fill(0.0);
                }
            }
            *moment = Tensor::from_vec(values, (n, d), moment.device())?;
        }
        Ok(())
    }

    /// The moments, named `PREFIX.m.VAR` and `PREFIX.v.VAR`.
    pub fn state(&self, prefix: &str) -> HashMap<String, Tensor> {
        let mut out = HashMap::new();
        for (i, (name, _)) in self.vars.iter().enumerate() {
            out.insert(format!("{prefix}.m.{name}"), self.first[i].clone());
            out.insert(format!("{prefix}.v.{name}"), self.second[i].clone());
        }
        out
    }

    /// Takes back moments written by [`Adam::state`] with the same prefix.
    pub fn load_state(
        &mut self,
        tensors: &HashMap<String, Tensor>,
        prefix: &str,
        steps: u64,
    ) -> Result<()> {
        for (i, (name, var)) in self.vars.iter().enumerate() {
            for (kind, slot) in [("m", &mut self.first[i]), ("v", &mut self.second[i])] {
                let key = format!("{prefix}.{kind}.{name}");
                let Some(t) = tensors.get(&key) else {
                    bail!("the checkpoint has no optimiser state '{key}'");
                };
                if t.dims() != var.dims() {
                    bail!(
                        "optimiser state '{key}' has shape {:?}, the variable {:?}",
                        t.dims(),
                        var.dims()
                    );
                }
                *slot = t.clone();
            }
        }
        self.steps = steps;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{DType, Device};

    /// Gradients of `sum(w^2)`.
    fn grads_of_sum_of_squares(w: &Var) -> GradStore {
        w.as_tensor()
            .sqr()
            .unwrap()
            .sum_all()
            .unwrap()
            .backward()
            .unwrap()
    }

    #[test]
    fn matches_hand_computed_updates() {
        // f(w) = sum(w^2): gradient 2w. Adam's first step moves each weight
        // by lr * sign(g) (m / sqrt(v) = g / |g| after bias correction).
        let w = Var::from_vec(vec![1.0f32, -2.0], 2, &Device::Cpu).unwrap();
        let mut adam = Adam::new(vec![("w".into(), w.clone())], 0.1).unwrap();
        adam.step(&grads_of_sum_of_squares(&w)).unwrap();
        let after: Vec<f32> = w.as_tensor().to_vec1().unwrap();
        assert!(
            (after[0] - 0.9).abs() < 1e-6 && (after[1] + 1.9).abs() < 1e-6,
            "{after:?}"
        );
        // Second step by hand: g = 2w, m and v from both gradients.
        let (g1, g2) = (2.0f64, 2.0 * 0.9);
        let m = 0.9 * 0.1 * g1 + 0.1 * g2;
        let v = 0.999 * 0.001 * g1 * g1 + 0.001 * g2 * g2;
        let expect = 0.9 - 0.1 * (m / (1.0 - 0.81)) / ((v / (1.0 - 0.998001)).sqrt() + 1e-8);
        adam.step(&grads_of_sum_of_squares(&w)).unwrap();
        let after: Vec<f32> = w.as_tensor().to_vec1().unwrap();
        assert!(
            (after[0] as f64 - expect).abs() < 1e-6,
            "{} vs {expect}",
            after[0]
        );
    }

    #[test]
    fn state_round_trips() {
        let w = Var::ones(3, DType::F32, &Device::Cpu).unwrap();
        let mut a = Adam::new(vec![("w".into(), w.clone())], 0.01).unwrap();
        a.step(&grads_of_sum_of_squares(&w)).unwrap();
        let state = a.state("net");
        let mut b = Adam::new(vec![("w".into(), w.clone())], 0.01).unwrap();
        b.load_state(&state, "net", a.steps).unwrap();
        assert_eq!(b.steps, 1);
        assert_eq!(
            b.first[0].to_vec1::<f32>().unwrap(),
            a.first[0].to_vec1::<f32>().unwrap()
        );
        assert!(b.load_state(&state, "bank", 1).is_err());
    }
}
