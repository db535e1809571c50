//! Adam (Kingma & Ba) over named variables, with its moments exportable:
//! candle's own optimiser keeps them private, and an exact resume needs them.
//! Rows of a 2-D variable can restart (a re-initialised proxy): their
//! moments go to zero and their bias corrections count their own updates,
//! so a restarted row moves as a fresh optimiser's first steps would.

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
    /// Per variable, the update count at which each row last restarted
    /// (`None`: no row ever did; every row counts from 0).
    restarts: Vec<Option<Vec<u64>>>,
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
            restarts: vec![None; vars.len()],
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
            let (m_hat, v_hat) = match &self.restarts[i] {
                None => ((&m / correct1)?, (&v / correct2)?),
                Some(started) => {
                    // Each row's own count of updates since it restarted.
                    let rows = started.len();
                    let correct = |beta: f64| -> Result<Tensor> {
                        let c: Vec<f32> = started
                            .iter()
                            .map(|&s| (1.0 - beta.powi((self.steps - s) as i32)) as f32)
                            .collect();
                        Tensor::from_vec(c, (rows, 1), m.device())
                    };
                    (
                        m.broadcast_div(&correct(BETA1)?)?,
                        v.broadcast_div(&correct(BETA2)?)?,
                    )
                }
            };
            let update = (m_hat / (v_hat.sqrt()? + EPS)?)? * self.learning_rate;
            var.set(&(var.as_tensor() - update?)?)?;
            self.first[i] = m;
            self.second[i] = v;
        }
        Ok(())
    }

    /// Restarts rows `rows` of variable `name` (a 2-D variable; rows of a
    /// re-initialised proxy start afresh): both moments zeroed, and their
    /// bias corrections counted from this update on.
    pub fn reset_rows(&mut self, name: &str, rows: &[usize]) -> Result<()> {
        let Some(i) = self.vars.iter().position(|(n, _)| n == name) else {
            bail!("no variable '{name}' to reset");
        };
        let n = self.first[i].dims2()?.0;
        let started = self.restarts[i].get_or_insert_with(|| vec![0; n]);
        for &r in rows {
            if r < n {
                started[r] = self.steps;
            }
        }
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

    /// Per variable that has restarted rows, the update count at which each
    /// row last restarted (for a checkpoint).
    pub fn restarts(&self) -> HashMap<String, Vec<u64>> {
        self.vars
            .iter()
            .zip(&self.restarts)
            .filter_map(|((name, _), r)| r.as_ref().map(|r| (name.clone(), r.clone())))
            .collect()
    }

    /// Takes back what [`Adam::restarts`] gave.
    pub fn load_restarts(&mut self, restarts: &HashMap<String, Vec<u64>>) -> Result<()> {
        for (i, (name, var)) in self.vars.iter().enumerate() {
            self.restarts[i] = match restarts.get(name) {
                None => None,
                Some(r) if Some(r.len()) == var.dims().first().copied() && var.rank() == 2 => {
                    if r.iter().any(|&s| s > self.steps) {
                        bail!("the restarts of '{name}' lie after the optimiser's steps");
                    }
                    Some(r.clone())
                }
                Some(r) => bail!(
                    "restarts of '{name}' for {} rows, the variable has shape {:?}",
                    r.len(),
                    var.dims()
                ),
            };
        }
        Ok(())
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
        grads_towards(w, &w.as_tensor().zeros_like().unwrap())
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

    /// Gradients of `sum((w - target)^2)`, row by row independent.
    fn grads_towards(w: &Var, target: &Tensor) -> GradStore {
        (w.as_tensor() - target)
            .unwrap()
            .sqr()
            .unwrap()
            .sum_all()
            .unwrap()
            .backward()
            .unwrap()
    }

    #[test]
    fn a_restarted_row_moves_as_a_fresh_optimiser() {
        let dev = Device::Cpu;
        let target = Tensor::new(&[[0.5f32, -1.0, 2.0], [3.0, 0.25, -0.75]], &dev).unwrap();
        let w =
            Var::from_tensor(&Tensor::new(&[[1.0f32, 1.0, 1.0], [-1.0, 2.0, 0.0]], &dev).unwrap())
                .unwrap();
        let mut adam = Adam::new(vec![("w".into(), w.clone())], 0.05).unwrap();
        for _ in 0..120 {
            adam.step(&grads_towards(&w, &target)).unwrap();
        }
        // Row 1 moves elsewhere and restarts, as a re-initialised proxy does.
        let row1 = Tensor::new(&[[-2.0f32, 1.5, 4.0]], &dev).unwrap();
        let rows = Tensor::cat(&[&w.as_tensor().narrow(0, 0, 1).unwrap(), &row1], 0).unwrap();
        w.set(&rows).unwrap();
        adam.reset_rows("w", &[1]).unwrap();
        let fresh = Var::from_tensor(&row1).unwrap();
        let mut fresh_adam = Adam::new(vec![("w".into(), fresh.clone())], 0.05).unwrap();
        let fresh_target = target.narrow(0, 1, 1).unwrap();
        for step in 0..10 {
            adam.step(&grads_towards(&w, &target)).unwrap();
            fresh_adam
                .step(&grads_towards(&fresh, &fresh_target))
                .unwrap();
            let got: Vec<f32> = w.as_tensor().get(1).unwrap().to_vec1().unwrap();
            let want: Vec<f32> = fresh.as_tensor().get(0).unwrap().to_vec1().unwrap();
            for (g, e) in got.iter().zip(&want) {
                assert!(
                    (g - e).abs() < 1e-6,
                    "step {step}: {got:?} vs a fresh {want:?}"
                );
            }
        }
        let restarts = adam.restarts();
        assert_eq!(restarts["w"], vec![0, 120]);
        // Row 0 kept its count: its bias corrections are the run's.
        let mut again = Adam::new(vec![("w".into(), w.clone())], 0.05).unwrap();
        again.load_state(&adam.state("p"), "p", adam.steps).unwrap();
        again.load_restarts(&restarts).unwrap();
        assert_eq!(again.restarts(), restarts);
        let mut late = HashMap::new();
        late.insert("w".to_string(), vec![0, 999]);
        assert!(again.load_restarts(&late).is_err());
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
