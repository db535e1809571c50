//! A training step's phases, in the order `Trainer::step` runs them:
//! sampling the episode's patches, the backbone's forward pass, the
//! objective's loss, the optimisers' step, and the epoch's end.

use candle_core::{Result, Tensor};
use rand::seq::SliceRandom;

use super::objective::{Episode, Terms};
use super::prefetch::{self, Prefetched, Sampled};
use super::prepared::Prepared;
use super::trainer::{EpochEndRun, StepReport, Trainer, epoch_order};
use crate::loss::regression;
use crate::scene::Label;

/// One episode's loss: `Lreg` and the objective's terms, and their sum.
pub(super) struct Losses {
    pub total: Tensor,
    pub regression: Tensor,
    pub terms: Terms,
}

impl Trainer {
    /// This step's episode ([`prefetch::draw`] on its scene): the one the
    /// last step drew ahead where it is the same draw, else drawn now.
    pub(super) fn sample(&mut self) -> Result<Sampled> {
        let scene = self.run.order[self.run.position];
        let ahead = self.prefetched.take();
        if let Some(s) = ahead.and_then(|p| p.take(scene, &mut self.run.rng)) {
            self.prefetch_taken += 1;
            return Ok(s);
        }
        prefetch::draw(
            &self.data,
            &self.config,
            &self.device,
            scene,
            &mut self.run.rng,
        )
    }

    /// Adam's step, with the next episode drawn beside it where the next
    /// step is this epoch's (the epoch's end draws from the generator).
    pub(super) fn optimise_and_draw(&mut self, loss: &Tensor) -> Result<bool> {
        let next = self.run.position + 1;
        if !self.prefetch || next >= self.run.order.len() {
            return self.optimise(loss);
        }
        let (data, config, device) = (self.data.clone(), self.config.clone(), self.device.clone());
        let (scene, rng) = (self.run.order[next], self.run.rng.clone());
        let (warmup, ahead) = rayon::join(
            || self.optimise(loss),
            move || Prefetched::draw(&data, &config, &device, scene, &rng),
        );
        self.prefetched = Some(ahead);
        warmup
    }

    /// Both patches' embeddings, normalised together (one batch) or apart.
    pub(super) fn forward(&self, e: &Sampled) -> Result<(Tensor, Tensor)> {
        let backbone = &self.model.backbone;
        let (query, support) = (&e.query, &e.support);
        if self.config.joint_norm {
            let (nh, features) = Prepared::stack(query, support)?;
            let emb = backbone.forward_t(&features, &nh, self.train_norm(0, 1))?;
            let nq = query.labels.len();
            return Ok((
                emb.narrow(0, 0, nq)?,
                emb.narrow(0, nq, support.labels.len())?,
            ));
        }
        Ok((
            backbone.forward_t(&query.features, &query.nh, self.train_norm(0, 2))?,
            backbone.forward_t(&support.features, &support.nh, self.train_norm(1, 2))?,
        ))
    }

    /// DESIGN.md's objective table: `Lreg` over the query positives with a
    /// known `a`, then the objective's segmentation terms (which count the
    /// bank's members).
    pub(super) fn losses(&mut self, e: &Sampled, emb_q: &Tensor, emb_s: &Tensor) -> Result<Losses> {
        let (query, support) = (&e.query, &e.support);
        let q_pos = query.indices(|i| query.labels[i] == Label::Positive);
        let q_pos_known: Vec<u32> = q_pos
            .iter()
            .copied()
            .filter(|&i| !query.traversability[i as usize].is_nan())
            .collect();
        let q_unl = query.indices(|i| query.labels[i] == Label::Unlabeled);
        let s_lab = support.indices(|i| support.labels[i] != Label::Unlabeled);
        let a = Tensor::from_slice(&query.traversability, query.labels.len(), &self.device)?;
        let t = self.model.regression.forward(emb_q)?;
        let regression = regression(&t, &a, &q_pos_known)?;
        let episode = Episode {
            segmenter: &self.model.segmenter,
            emb_q,
            emb_s,
            q_pos: &q_pos,
            q_unl: &q_unl,
            s_lab: &s_lab,
            s_labels: &support.labels,
            fewshot: &self.config.fewshot,
            per_class: self.config.proxy.per_class,
        };
        let family = self.config.objective.family();
        let terms = family.episode(&episode, &mut self.run.counts)?;
        let total =
            (((&regression + &terms.segmentation)? + &terms.unlabeled)? + &terms.regulariser)?;
        Ok(Losses {
            total,
            regression,
            terms,
        })
    }

    /// The support patch's labelled embeddings join the epoch's sample,
    /// where its end may fit EM on them.
    pub(super) fn keep_support(&mut self, e: &Sampled, emb_s: &Tensor) -> Result<()> {
        if !self.keeps_epoch_support() {
            return Ok(());
        }
        let emb = emb_s.detach().flatten_all()?.to_vec1::<f32>()?;
        self.run.epoch_support.offer(
            &emb,
            self.config.backbone.embedding_dim,
            &e.support.labels,
            self.config.reinit_support_points,
            &mut self.run.rng,
        );
        Ok(())
    }

    /// Adam's step on the bank, and on the network unless the warm-up
    /// holds it; whether it did.
    pub(super) fn optimise(&mut self, loss: &Tensor) -> Result<bool> {
        let grads = loss.backward()?;
        let warmup = self.config.warmup_at(self.run.epoch);
        if let Some(adam) = &mut self.run.adam_bank {
            adam.step(&grads)?;
        }
        if !warmup {
            self.run.adam_network.step(&grads)?;
        }
        Ok(warmup)
    }

    /// What the step did, before the epoch's end adds to it.
    pub(super) fn report(&self, losses: &Losses, value: f64, warmup: bool) -> Result<StepReport> {
        let scalar = |t: &Tensor| -> Result<f64> { Ok(t.to_scalar::<f32>()? as f64) };
        Ok(StepReport {
            step: self.run.step + 1,
            epoch: self.run.epoch,
            learning_rate: self.run.learning_rate,
            loss: value,
            regression: scalar(&losses.regression)?,
            segmentation: scalar(&losses.terms.segmentation)?,
            unlabeled: scalar(&losses.terms.unlabeled)?,
            regulariser: scalar(&losses.terms.regulariser)?,
            warmup,
            network_steps: self.network_steps(),
            ..StepReport::default()
        })
    }

    /// The epoch's end: the saved model's norms calibrated (last epoch),
    /// the bank's health, the objective's part (re-initialisation or
    /// prototypes), the counts cleared at a span's end, the next epoch's
    /// order and the rates' decay.
    pub(super) fn end_epoch(&mut self, report: &mut StepReport) -> Result<()> {
        report.epoch_end = true;
        // A fine-tune's saved model is calibrated on fresh patches (its
        // steps' sit on its strokes); a fresh run's, by default, ends on
        // its last steps' mean as every epoch does.
        if self.run.epoch + 1 == self.config.run_epochs()
            && self.config.calibration_patches() > 0
            && !self.keeps_norms()
        {
            self.calibrate_norms()?;
        }
        // Membership is counted over spans of a pass (or of `membership_epochs`).
        let span_end = self.span_ends_this_epoch();
        if self.model.bank().is_some() {
            report.empty_proxies = self.empty_proxies();
            report.bank = self.model.bank_health(Some(&self.run.counts))?;
        }
        let family = self.config.objective.family();
        if let Some(moved) = family.epoch_end(&mut EpochEndRun {
            trainer: self,
            span_end,
        })? {
            report.reinitialised = moved.iter().map(|c| c.moved.len()).sum();
            report.reinit_redrawn = moved.iter().map(|c| c.redrawn).sum();
            report.bank_after_reinit = self.model.bank_health(Some(&self.run.counts))?;
        }
        if span_end {
            self.run.counts.iter_mut().for_each(|c| *c = 0);
        }
        self.run.epoch_support.take();
        self.next_epoch(report.warmup);
        Ok(())
    }

    /// The next epoch's order of query scenes and learning rates.
    fn next_epoch(&mut self, warmup: bool) {
        let run = &mut self.run;
        run.position = 0;
        run.epoch += 1;
        let n = self.data.query.len();
        let steps = self.config.epoch_steps(n);
        if steps == n {
            run.order.shuffle(&mut run.rng);
        } else {
            run.order = epoch_order(n, steps, &mut run.turn, &mut run.rng);
        }
        // With the warm-up on top, the network's schedule starts after it.
        if !(self.config.warmup_on_top && warmup) {
            run.learning_rate *= self.config.learning_rate_decay;
        }
        run.adam_network.learning_rate = run.learning_rate;
        if let Some(adam) = &mut run.adam_bank {
            adam.learning_rate = run.learning_rate * self.config.proxy_learning_rate_factor;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::Label;
    use crate::train::Objective;
    use crate::train::trainer::Trainer;
    use crate::train::trainer::tests::{tiny, tiny_config, tiny_data};

    fn values(t: &candle_core::Tensor) -> Vec<f32> {
        t.flatten_all().unwrap().to_vec1().unwrap()
    }

    #[test]
    fn sampling_draws_a_query_and_a_balanced_support_patch_from_the_seed() {
        let (mut a, mut b) = (
            tiny(Objective::Traverse, 2, 3),
            tiny(Objective::Traverse, 2, 3),
        );
        let (x, y) = (a.sample().unwrap(), b.sample().unwrap());
        assert_eq!(x.query.labels, y.query.labels, "one seed, one episode");
        assert_eq!(x.query.labels.len(), 512);
        // Query scenes hold positives and unlabelled points only.
        assert!(!x.query.labels.contains(&Label::Negative));
        assert!(x.support.labels.contains(&Label::Positive));
        assert!(x.support.labels.contains(&Label::Negative));
        let other = a.sample().unwrap();
        assert_ne!(other.query.order, x.query.order, "the rng moves on");
    }

    #[test]
    fn the_forward_pass_embeds_both_patches_together_or_apart() {
        for joint in [true, false] {
            let mut config = tiny_config(Objective::Proxy, 2, 1);
            config.joint_norm = joint;
            let mut t = Trainer::new(config, tiny_data()).unwrap();
            let e = t.sample().unwrap();
            let (q, s) = t.forward(&e).unwrap();
            let dim = t.config.backbone.embedding_dim;
            assert_eq!(q.dims(), [e.query.labels.len(), dim]);
            assert_eq!(s.dims(), [e.support.labels.len(), dim]);
        }
    }

    #[test]
    fn the_loss_is_its_terms_summed_and_counts_the_banks_members() {
        for objective in [Objective::Supervised, Objective::Traverse] {
            let mut t = tiny(objective, 2, 1);
            let e = t.sample().unwrap();
            let (q, s) = t.forward(&e).unwrap();
            let losses = t.losses(&e, &q, &s).unwrap();
            let part = |x: &candle_core::Tensor| values(x)[0];
            let sum = part(&losses.regression)
                + part(&losses.terms.segmentation)
                + part(&losses.terms.unlabeled)
                + part(&losses.terms.regulariser);
            assert!((part(&losses.total) - sum).abs() < 1e-6, "{objective:?}");
            let counted: u64 = t.run.counts.iter().sum();
            match objective {
                // No bank: nothing counted, no Lu.
                Objective::Supervised => {
                    assert_eq!(counted, 0);
                    assert_eq!(part(&losses.terms.unlabeled), 0.0);
                }
                _ => {
                    let labelled = e.support.labels.iter().filter(|&&l| l != Label::Unlabeled);
                    assert_eq!(counted as usize, e.query.labels.len() + labelled.count());
                    assert!(part(&losses.terms.unlabeled) > 0.0);
                }
            }
        }
    }

    #[test]
    fn the_optimiser_holds_the_network_through_the_warm_up() {
        let mut t = tiny(Objective::Traverse, 2, 1);
        let network = |t: &Trainer| -> Vec<f32> {
            t.network_vars()
                .iter()
                .flat_map(|v| values(v.as_tensor()))
                .collect()
        };
        let bank = |t: &Trainer| values(t.bank_var.as_ref().unwrap().as_tensor());
        let (n0, b0) = (network(&t), bank(&t));
        let e = t.sample().unwrap();
        let (q, s) = t.forward(&e).unwrap();
        let loss = t.losses(&e, &q, &s).unwrap().total;
        assert!(t.optimise(&loss).unwrap(), "epoch 0 is the warm-up");
        assert_eq!(network(&t), n0);
        assert_ne!(bank(&t), b0);
        t.run.epoch = 1;
        let e = t.sample().unwrap();
        let (q, s) = t.forward(&e).unwrap();
        let loss = t.losses(&e, &q, &s).unwrap().total;
        assert!(!t.optimise(&loss).unwrap());
        assert_ne!(network(&t), n0);
    }

    #[test]
    fn the_epochs_end_clears_the_counts_and_decays_the_rates() {
        let mut t = tiny(Objective::Proxy, 3, 1);
        t.config.membership_epochs = 1;
        t.run.counts.iter_mut().step_by(2).for_each(|c| *c = 5);
        t.run.position = t.run.order.len();
        let rate = t.run.learning_rate;
        let mut report = super::super::trainer::StepReport::default();
        t.end_epoch(&mut report).unwrap();
        assert!(report.epoch_end);
        assert_eq!(report.empty_proxies, t.run.counts.len() / 2);
        assert!(report.bank.is_some());
        assert_eq!((t.run.epoch, t.run.position), (1, 0));
        assert!(
            t.run.counts.iter().all(|&c| c == 0),
            "a span's end clears them"
        );
        // The warm-up epoch is the first of `epochs` here: the rate decays.
        assert_eq!(t.run.learning_rate, rate * t.config.learning_rate_decay);
        assert_eq!(t.run.adam_network.learning_rate, t.run.learning_rate);
    }
}
