//! The trainer: episodes of a query patch and a support patch, the chosen
//! objective, Adam with exponential decay, the proxies-only warm-up, and
//! re-initialisation of empty proxies at the end of each epoch.

use std::sync::Arc;

use candle_core::{Device, Tensor, Var};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::adam::Adam;
use super::config::{ReinitEmbeddings, TrainConfig};
use super::data::{SceneData, TrainData};
use super::error::TrainError;
use super::objective::EpochEnd;
use super::prefetch::Prefetched;
use super::prepared::Prepared;
use super::run_state::RunState;

type Result<T> = candle_core::Result<T>;
use super::init::seeded_init;
use super::model::Model;
use crate::bank::em;
use crate::bank::health::BankHealth;
#[cfg(test)]
use crate::bank::health::bank_health;
use crate::bank::reinit;
use crate::model::Norm;
use crate::scene::Label;

/// What one step did: every loss term, the schedule, the bank's occupancy.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StepReport {
    /// Steps done so far, this one included.
    pub step: usize,
    /// The epoch this step belonged to (from 0).
    pub epoch: usize,
    pub epoch_end: bool,
    pub learning_rate: f64,
    pub loss: f64,
    /// `Lreg` over the query positives.
    pub regression: f64,
    /// Segmentation (SoftTriple or BCE) over query positives and support.
    pub segmentation: f64,
    /// `Lu` over the unlabeled query points (0 unless the objective uses it).
    pub unlabeled: f64,
    pub regulariser: f64,
    /// Only the bank was optimised (warm-up).
    pub warmup: bool,
    /// Proxies no point took this epoch, or since the start of its span of
    /// `membership_epochs` (reported at the epoch's end).
    pub empty_proxies: usize,
    /// Proxies re-initialised at the epoch's end.
    pub reinitialised: usize,
    /// Of those, the ones drawn again because their first draw lay within
    /// cosine 0.9 of another proxy (of its class or of the other).
    #[serde(skip_serializing_if = "is_zero")]
    pub reinit_redrawn: usize,
    /// Steps so far, this one included, in which the network was trained
    /// (not frozen by the warm-up).
    pub network_steps: usize,
    /// The bank's health at the epoch's end, before re-initialisation;
    /// `occupied` counts the proxies points took this span.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bank: Option<BankHealth>,
    /// The bank's health right after a re-initialisation (`occupied` as in
    /// `bank`: the moved proxies had no points).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bank_after_reinit: Option<BankHealth>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

impl StepReport {
    /// The classes (`"positive"`, `"negative"`) a re-initialisation left
    /// with fewer distinct proxies than it found.
    pub fn reinit_lost_distinct(&self) -> Vec<&'static str> {
        let (Some(before), Some(after)) = (&self.bank, &self.bank_after_reinit) else {
            return Vec::new();
        };
        let mut lost = Vec::new();
        if after.positive.distinct < before.positive.distinct {
            lost.push("positive");
        }
        if after.negative.distinct < before.negative.distinct {
            lost.push("negative");
        }
        lost
    }
}

/// A training run you step.
pub struct Trainer {
    pub config: TrainConfig,
    /// The networks being trained.
    pub model: Model,
    pub(super) device: Device,
    pub(super) bank_var: Option<Var>,
    pub(super) data: Arc<TrainData>,
    /// The next episode, drawn beside the last step's backward pass.
    pub(super) prefetched: Option<Prefetched>,
    /// Whether steps draw the next episode ahead (tests compare without).
    pub(super) prefetch: bool,
    /// Steps that took the episode drawn ahead.
    pub(super) prefetch_taken: usize,
    /// Where the run stands: what a checkpoint keeps besides the model.
    pub(super) run: RunState,
}

/// Batch statistics that leave the running ones as they are.
const FROZEN_BATCH: Norm = Norm::Batch { momentum: 0.0 };

impl Trainer {
    pub fn new(
        mut config: TrainConfig,
        data: TrainData,
    ) -> std::result::Result<Trainer, TrainError> {
        check_data(&data)?;
        config.validate()?;
        config.fine_tune = false;
        let model = Model::new(config.clone())?;
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        seeded_init(&model.varmap, &mut rng)?;
        let mut turn = Vec::new();
        let order = epoch_order(
            data.query.len(),
            config.epoch_steps(data.query.len()),
            &mut turn,
            &mut rng,
        );
        Ok(Trainer::assemble(model, data, rng, order, turn)?)
    }

    /// Goes on training `model` (a finished run's) on `data` for `epochs`
    /// more, from `learning_rate`: a fresh schedule, fresh Adam moments, no
    /// warm-up and no re-initialisation (its bank is trained; re-initialising
    /// empties in a short run at a low rate cost the bundled model 0.008 to
    /// 0.010 mIoU on the sample eval scenes, app/docs/TRAINING.md). The
    /// model's configuration records the fine-tune's epochs and rate.
    pub fn fine_tune(
        mut model: Model,
        epochs: usize,
        learning_rate: f64,
        data: TrainData,
    ) -> std::result::Result<Trainer, TrainError> {
        check_data(&data)?;
        model.config.epochs = epochs;
        model.config.learning_rate = learning_rate;
        model.config.warmup_epochs = 0;
        model.config.reinit_stop_epochs = epochs;
        model.config.fine_tune = true;
        model.config.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(model.config.seed ^ 0x5eed_f1e7);
        let mut turn = Vec::new();
        let order = epoch_order(
            data.query.len(),
            model.config.epoch_steps(data.query.len()),
            &mut turn,
            &mut rng,
        );
        Ok(Trainer::assemble(model, data, rng, order, turn)?)
    }

    /// A trainer at the start of an epoch around `model`; the caller
    /// restores any saved progress.
    pub(super) fn assemble(
        model: Model,
        data: TrainData,
        rng: ChaCha8Rng,
        order: Vec<usize>,
        turn: Vec<usize>,
    ) -> Result<Trainer> {
        let config = model.config.clone();
        let device = model.device.clone();
        let (network_vars, bank_var) = {
            let vars = model.varmap.data().lock().expect("varmap lock");
            let mut names: Vec<&String> = vars.keys().collect();
            names.sort();
            // Batch-norm statistics are updated by the forward pass, not by Adam.
            let network = names
                .iter()
                .filter(|n| !n.starts_with("bank.") && !n.contains("running_"))
                .map(|n| ((*n).clone(), vars[*n].clone()))
                .collect::<Vec<_>>();
            (network, vars.get("bank.proxies").cloned())
        };
        let adam_network = Adam::new(network_vars, config.learning_rate)?;
        // The few-shot baselines' prototypes come from support, not Adam.
        let adam_bank = bank_var
            .as_ref()
            .filter(|_| config.objective.learns_bank())
            .map(|v| {
                Adam::new(
                    vec![("bank.proxies".into(), v.clone())],
                    config.learning_rate * config.proxy_learning_rate_factor,
                )
            })
            .transpose()?;
        let proxies = 2 * config.proxy.per_class;
        Ok(Trainer {
            run: RunState {
                rng,
                order,
                turn,
                position: 0,
                epoch: 0,
                step: 0,
                learning_rate: config.learning_rate,
                counts: vec![0; proxies],
                adam_network,
                adam_bank,
                epoch_support: Default::default(),
            },
            config,
            model,
            device,
            bank_var,
            data: Arc::new(data),
            prefetched: None,
            prefetch: true,
            prefetch_taken: 0,
        })
    }

    pub fn epoch(&self) -> usize {
        self.run.epoch
    }

    pub fn steps_per_epoch(&self) -> usize {
        self.run.order.len()
    }

    /// Steps done so far.
    pub fn steps_done(&self) -> usize {
        self.run.step
    }

    /// Steps of the whole run (the warm-up's included).
    pub fn total_steps(&self) -> usize {
        self.config.run_epochs() * self.run.order.len()
    }

    /// Steps so far in which the network was trained.
    pub fn network_steps(&self) -> usize {
        self.run.adam_network.steps as usize
    }

    pub fn done(&self) -> bool {
        self.run.epoch >= self.config.run_epochs()
    }

    /// One episode: a query patch and a support patch, forward, loss, Adam;
    /// at the epoch's last step, the epoch's end.
    pub fn step(&mut self) -> std::result::Result<StepReport, TrainError> {
        if self.done() {
            return Err(TrainError::Done {
                epochs: self.config.run_epochs(),
            });
        }
        let episode = self.sample()?;
        let (emb_q, emb_s) = self.forward(&episode)?;
        let losses = self.losses(&episode, &emb_q, &emb_s)?;
        self.keep_support(&episode, &emb_s)?;
        let value = losses.total.to_scalar::<f32>()? as f64;
        if !value.is_finite() {
            return Err(TrainError::Diverged {
                value,
                step: self.run.step + 1,
                epoch: self.run.epoch,
            });
        }
        let warmup = self.optimise_and_draw(&losses.total)?;
        let mut report = self.report(&losses, value, warmup)?;
        self.run.step += 1;
        self.run.position += 1;
        if self.run.position == self.run.order.len() {
            self.end_epoch(&mut report)?;
        }
        Ok(report)
    }

    /// How a training forward updates the running statistics: an equal
    /// mean over the epoch's last `norm_calibration_steps` steps (forward
    /// `part` of `parts` a step), else the running average.
    pub(super) fn train_norm(&self, part: usize, parts: usize) -> Norm {
        if self.keeps_norms() {
            return Norm::Batch { momentum: 0.0 };
        }
        let window = self.config.norm_calibration_steps.min(self.run.order.len());
        let from = self.run.order.len() - window;
        if window == 0 || self.run.position < from {
            return Norm::TRAIN;
        }
        let seen = (self.run.position - from) * parts + part;
        Norm::Batch {
            momentum: 1.0 / (seen + 1) as f64,
        }
    }

    /// Whether this run leaves the running statistics alone: a fine-tune
    /// that keeps the model's own.
    pub(super) fn keeps_norms(&self) -> bool {
        self.config.fine_tune && self.config.fine_tune_keeps_norms
    }

    /// Every batch norm's running statistics, concatenated by name.
    pub fn running_statistics(&self) -> Result<Vec<f32>> {
        let vars = self.model.varmap.data().lock().expect("varmap lock");
        let mut names: Vec<&String> = vars.keys().filter(|n| n.contains("running_")).collect();
        names.sort();
        let mut out = Vec::new();
        for n in names {
            out.extend(vars[n].flatten_all()?.to_vec1::<f32>()?);
        }
        Ok(out)
    }

    /// Sets the running statistics from `patches` fresh patches drawn by
    /// `seed`, as `calibration_patches` does at a run's end (to
    /// measure how far the steps' mean lies from it).
    pub fn calibrate_norms_on(&mut self, patches: usize, seed: u64) -> Result<()> {
        self.calibrate_norms_seeded(patches, seed)
    }

    /// Sets every batch norm's running statistics to the mean of the batch
    /// statistics of random patches (as inference lays them) of the query
    /// and support scenes, with the current weights. Its own generator, so
    /// training draws the same patches with or without it.
    pub(super) fn calibrate_norms(&mut self) -> Result<()> {
        self.calibrate_norms_seeded(
            self.config.calibration_patches(),
            self.config.seed ^ (self.run.epoch as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15),
        )
    }

    fn calibrate_norms_seeded(&mut self, count: usize, seed: u64) -> Result<()> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = self.config.patch_points;
        let backbone = &self.config.backbone;
        if self.config.joint_norm {
            // Batches as training makes them: a query and a support patch.
            for i in 0..count {
                let q = &self.data.query[i % self.data.query.len()];
                let s = &self.data.support[i % self.data.support.len()];
                let query = Prepared::new(
                    &q.random_patch(n, &mut rng),
                    backbone,
                    &mut rng,
                    &self.device,
                )?;
                // A fine-tune's support is a few strokes, and its balanced
                // patches would all sit on them: statistics for inference
                // come from patches anywhere, as inference lays them.
                let support_patch = if self.config.fine_tune {
                    s.random_patch(n, &mut rng)
                } else {
                    s.balanced_patch(n, &mut rng)
                };
                let support = Prepared::new(&support_patch, backbone, &mut rng, &self.device)?;
                let (nh, features) = Prepared::stack(&query, &support)?;
                let momentum = 1.0 / (i + 1) as f64;
                self.model
                    .backbone
                    .forward_t(&features, &nh, Norm::Batch { momentum })?;
            }
            return Ok(());
        }
        let scenes: Vec<&SceneData> = self.data.query.iter().chain(&self.data.support).collect();
        for i in 0..count {
            let patch = scenes[i % scenes.len()].random_patch(n, &mut rng);
            let prepared = Prepared::new(&patch, backbone, &mut rng, &self.device)?;
            let momentum = 1.0 / (i + 1) as f64;
            self.model.backbone.forward_t(
                &prepared.features,
                &prepared.nh,
                Norm::Batch { momentum },
            )?;
        }
        Ok(())
    }

    /// Embeds the support set (as many balanced patches of each support
    /// scene as `reinit_support_patches` says, each point once), fits EM
    /// per class, and moves each empty proxy to a perturbed draw of its
    /// class's data, distinct from every other proxy of the class.
    fn reinitialise(&mut self) -> Result<[reinit::ClassReinit; 2]> {
        let dim = self.config.backbone.embedding_dim;
        let by_class = if self.keeps_epoch_support() && self.run.epoch_support.has_both() {
            self.run.epoch_support.take()
        } else {
            self.support_embeddings(self.config.reinit_batch_stats)?
        };
        let (iters, kappa) = (self.config.em_iterations, self.config.em_concentration);
        let k = self.config.proxy.per_class;
        let mixtures: Vec<em::Mixture> = (0..2)
            .map(|c| {
                let empty = self.run.counts[c * k..(c + 1) * k]
                    .iter()
                    .filter(|&&n| n == 0)
                    .count();
                let m = match self.config.em_components {
                    0 => empty.max(1),
                    m => m,
                };
                em::fit(&by_class[c], dim, m, iters, kappa, &mut self.run.rng)
            })
            .collect();
        let var = self
            .bank_var
            .as_ref()
            .expect("metric objectives have a bank");
        let mut proxies = var.as_tensor().flatten_all()?.to_vec1::<f32>()?;
        let options = reinit::Reinit {
            sigma: self.config.reinit_sigma,
            from: self.config.reinit_from,
            share_centres: self.config.reinit_share_centres,
            bank_scale: self.config.reinit_bank_scale,
        };
        let support = |c: usize| reinit::ClassSupport {
            mixture: &mixtures[c],
            embeddings: &by_class[c],
            kappa,
        };
        let moved = reinit::reinit_empty(
            &mut proxies,
            &self.run.counts,
            [support(0), support(1)],
            &options,
            &mut self.run.rng,
        );
        var.set(&Tensor::from_vec(proxies, var.shape(), &self.device)?)?;
        if self.config.reinit_reset_moments
            && let Some(adam) = &mut self.run.adam_bank
        {
            let changed: Vec<usize> = moved.iter().flat_map(|c| c.moved.iter().copied()).collect();
            adam.reset_rows("bank.proxies", &changed)?;
        }
        Ok(moved)
    }

    /// The support set's labelled embeddings by class (positive first), as
    /// re-initialisation and the few-shot prototypes take them: as many
    /// balanced patches of each support scene as `reinit_support_patches`
    /// says, each point once, at most `reinit_support_points` a class;
    /// `as_trained`: on batch statistics as the loss sees them, else on the
    /// running ones as inference does.
    fn support_embeddings(&mut self, as_trained: bool) -> Result<[Vec<f32>; 2]> {
        let dim = self.config.backbone.embedding_dim;
        let mut by_class: [Vec<f32>; 2] = [Vec::new(), Vec::new()];
        let n = self.config.patch_points;
        for s in 0..self.data.support.len() {
            let scene = &self.data.support[s];
            let patches = match self.config.reinit_support_patches {
                0 => scene.labelled_count().div_ceil(n.max(1)).max(1),
                p => p,
            };
            let mut seen = vec![false; scene.len()];
            for _ in 0..patches {
                let patch = self.data.support[s].balanced_patch(n, &mut self.run.rng);
                let prepared = Prepared::new(
                    &patch,
                    &self.config.backbone,
                    &mut self.run.rng,
                    &self.device,
                )?;
                let emb = if as_trained {
                    self.embed_as_trained(&prepared)?
                } else {
                    self.model.backbone.forward_t(
                        &prepared.features,
                        &prepared.nh,
                        Norm::Running,
                    )?
                };
                let emb = emb.to_vec2::<f32>()?;
                for ((row, label), &point) in emb.iter().zip(&prepared.labels).zip(&prepared.order)
                {
                    let point = patch.indices[point as usize] as usize;
                    if std::mem::replace(&mut seen[point], true) {
                        continue;
                    }
                    match label {
                        Label::Positive => by_class[0].extend(row),
                        Label::Negative => by_class[1].extend(row),
                        Label::Unlabeled => {}
                    }
                }
            }
        }
        let cap = self.config.reinit_support_points;
        for rows in &mut by_class {
            if cap > 0 && rows.len() / dim > cap {
                *rows = sample_rows(rows, dim, cap, &mut self.run.rng);
            }
        }
        Ok(by_class)
    }

    /// A support patch's embeddings as the loss sees them: normalised on
    /// batch statistics, next to a query patch where training pairs them;
    /// the running statistics stay as they are.
    fn embed_as_trained(&mut self, support: &Prepared) -> Result<Tensor> {
        let backbone = &self.model.backbone;
        if !self.config.joint_norm {
            return backbone.forward_t(&support.features, &support.nh, FROZEN_BATCH);
        }
        let q = rand::Rng::random_range(&mut self.run.rng, 0..self.data.query.len());
        let patch = self.data.query[q].random_patch(self.config.patch_points, &mut self.run.rng);
        let query = Prepared::new(
            &patch,
            &self.config.backbone,
            &mut self.run.rng,
            &self.device,
        )?;
        let (nh, features) = Prepared::stack(&query, support)?;
        let emb = self
            .model
            .backbone
            .forward_t(&features, &nh, FROZEN_BATCH)?;
        emb.narrow(0, query.labels.len(), support.labels.len())
    }

    /// Proxies no point took this span.
    /// The run is in its last epochs, where the bank settles.
    pub(super) fn settling(&self) -> bool {
        self.run.epoch + self.config.reinit_stop_epochs >= self.config.run_epochs()
    }

    /// This epoch ends a span of membership counting.
    pub(super) fn span_ends_this_epoch(&self) -> bool {
        let span = self.config.membership_span(self.data.query.len());
        (self.run.epoch + 1).is_multiple_of(span)
    }

    /// Whether this epoch's steps keep their support embeddings: its end
    /// may re-initialise from them.
    pub(super) fn keeps_epoch_support(&self) -> bool {
        self.config.reinit_embeddings == ReinitEmbeddings::Steps
            && self.config.reinit_batch_stats
            && self.config.objective.family().epoch_end_embeds_support()
            && self.span_ends_this_epoch()
            && !self.settling()
    }

    pub(super) fn empty_proxies(&self) -> usize {
        self.run.counts.iter().filter(|&&c| c == 0).count()
    }

    /// Trainable variables other than the bank (for tests and inspection).
    pub fn network_vars(&self) -> Vec<Var> {
        self.run
            .adam_network
            .vars()
            .map(|(_, v)| v.clone())
            .collect()
    }
}

/// The trainer at an epoch's end, as its objective sees it.
pub(super) struct EpochEndRun<'a> {
    pub trainer: &'a mut Trainer,
    pub span_end: bool,
}

impl EpochEnd for EpochEndRun<'_> {
    fn span_end(&self) -> bool {
        self.span_end
    }

    fn settling(&self) -> bool {
        self.trainer.settling()
    }

    fn empty_proxies(&self) -> usize {
        self.trainer.empty_proxies()
    }

    fn reinitialise_empty(&mut self) -> Result<[reinit::ClassReinit; 2]> {
        self.trainer.reinitialise()
    }

    fn support_embeddings(&mut self) -> Result<[Vec<f32>; 2]> {
        self.trainer.support_embeddings(false)
    }

    fn bank_rows(&self) -> Result<Vec<f32>> {
        self.bank_var()?.as_tensor().flatten_all()?.to_vec1::<f32>()
    }

    fn set_bank_rows(&mut self, rows: Vec<f32>) -> Result<()> {
        let var = self.bank_var()?;
        var.set(&Tensor::from_vec(rows, var.shape(), &self.trainer.device)?)
    }

    fn embedding_dim(&self) -> usize {
        self.trainer.config.backbone.embedding_dim
    }

    fn per_class(&self) -> usize {
        self.trainer.config.proxy.per_class
    }
}

impl EpochEndRun<'_> {
    fn bank_var(&self) -> Result<&Var> {
        match &self.trainer.bank_var {
            Some(v) => Ok(v),
            None => candle_core::bail!("this objective has no bank"),
        }
    }
}

/// `keep` rows of `dim` values drawn from `rows` without replacement, in
/// their original order.
fn sample_rows(rows: &[f32], dim: usize, keep: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    let n = rows.len() / dim;
    let mut picked = rand::seq::index::sample(rng, n, keep.min(n)).into_vec();
    picked.sort_unstable();
    picked
        .iter()
        .flat_map(|&i| rows[i * dim..(i + 1) * dim].iter().copied())
        .collect()
}

/// The query scene of each step of an epoch: shuffled turns through the
/// `n` query scenes until `steps` are taken, starting with what `turn`
/// holds of the last epoch's; what this epoch leaves of its turn stays in
/// `turn` for the next.
pub(super) fn epoch_order(
    n: usize,
    steps: usize,
    turn: &mut Vec<usize>,
    rng: &mut ChaCha8Rng,
) -> Vec<usize> {
    let mut order = Vec::with_capacity(steps);
    while order.len() < steps && n > 0 {
        if turn.is_empty() {
            *turn = (0..n).collect();
            turn.shuffle(rng);
        }
        let take = (steps - order.len()).min(turn.len());
        order.extend(turn.drain(..take));
    }
    order
}

/// Training needs both kinds of scene.
pub(super) fn check_data(data: &TrainData) -> std::result::Result<(), TrainError> {
    if data.query.is_empty() {
        return Err(TrainError::Data("no query scenes to train on".into()));
    }
    if data.support.is_empty() {
        return Err(TrainError::Data("no support scenes to train on".into()));
    }
    Ok(())
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::scene::Scene;
    use crate::train::Objective;
    use crate::train::data::SceneData;

    /// A small world: flat ground (positive) with boxes (negative).
    fn scene(seed: u64, role_query: bool) -> Scene {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut pts = Vec::new();
        let mut labels = Vec::new();
        for i in 0..1600 {
            let (x, y) = ((i % 40) as f32 * 0.2, (i / 40) as f32 * 0.2);
            let on_box = ((x / 2.0) as i32 + (y / 2.0) as i32) % 3 == 0;
            let z = if on_box {
                0.6 + rand::Rng::random_range(&mut rng, 0.0..0.4)
            } else {
                0.0
            };
            pts.push([x, y, z]);
            labels.push(if on_box {
                Label::Negative
            } else {
                Label::Positive
            });
        }
        let mut s = Scene::from_positions(pts);
        if role_query {
            s.traversability = Some(
                labels
                    .iter()
                    .map(|&l| if l == Label::Positive { 0.7 } else { f32::NAN })
                    .collect(),
            );
            s.labels = labels
                .iter()
                .map(|&l| {
                    if l == Label::Positive {
                        Label::Positive
                    } else {
                        Label::Unlabeled
                    }
                })
                .collect();
        } else {
            s.labels = labels;
        }
        s
    }

    pub(crate) fn tiny_config(objective: Objective, epochs: usize, seed: u64) -> TrainConfig {
        TrainConfig {
            objective,
            epochs,
            steps_per_epoch: 0,
            seed,
            learning_rate: 1e-2,
            warmup_epochs: 1,
            patch_points: 512,
            em_components: 4,
            // Runs of a few epochs: re-initialisation to the last one.
            reinit_stop_epochs: 0,
            proxy: crate::bank::proxy::ProxyConfig {
                per_class: 8,
                ..Default::default()
            },
            ..TrainConfig::default()
        }
    }

    pub(crate) fn tiny_data() -> TrainData {
        TrainData {
            query: vec![
                SceneData::new(&scene(1, true)),
                SceneData::new(&scene(2, true)),
            ],
            support: vec![SceneData::new(&scene(3, false))],
        }
    }

    pub(crate) fn tiny(objective: Objective, epochs: usize, seed: u64) -> Trainer {
        Trainer::new(tiny_config(objective, epochs, seed), tiny_data()).unwrap()
    }

    /// An uninterrupted tiny run's six steps, and a second run of the same
    /// seed stopped after `steps`, with its reports.
    fn straight_and_stopped(
        seed: u64,
        steps: usize,
    ) -> (Vec<StepReport>, Trainer, Vec<StepReport>) {
        let straight = {
            let mut t = tiny(Objective::Traverse, 3, seed);
            (0..6).map(|_| t.step().unwrap()).collect()
        };
        let mut stopped = tiny(Objective::Traverse, 3, seed);
        let reports = (0..steps).map(|_| stopped.step().unwrap()).collect();
        (straight, stopped, reports)
    }

    #[test]
    fn a_run_resumed_mid_epoch_keeps_the_epochs_support_sample() {
        let (straight, first, mut resumed) = straight_and_stopped(8, 3);
        let dir = tempfile::tempdir().unwrap();
        assert!(!resumed[2].epoch_end, "saved mid-epoch");
        let kept = first.run.epoch_support.clone();
        assert!(kept.has_both(), "the step kept its support embeddings");
        first.save_checkpoint(dir.path()).unwrap();
        drop(first);
        let mut second = Trainer::resume(dir.path(), tiny_data(), None).unwrap();
        assert_eq!(second.run.epoch_support, kept);
        while !second.done() {
            resumed.push(second.step().unwrap());
        }
        assert_eq!(straight, resumed);
        assert_eq!(
            second.run.epoch_support,
            Default::default(),
            "an epoch's end takes its sample"
        );
    }

    #[test]
    fn fresh_embeddings_keep_no_sample() {
        let mut config = tiny_config(Objective::Traverse, 2, 8);
        config.reinit_embeddings = ReinitEmbeddings::Fresh;
        let mut t = Trainer::new(config, tiny_data()).unwrap();
        t.step().unwrap();
        assert_eq!(t.run.epoch_support, Default::default());
        let mut t = tiny(Objective::Proxy, 2, 8);
        t.step().unwrap();
        assert_eq!(
            t.run.epoch_support,
            Default::default(),
            "an objective that does not re-initialise keeps none"
        );
    }

    #[test]
    fn a_resumed_run_continues_exactly() {
        let (straight, first, mut resumed) = straight_and_stopped(7, 2);
        let dir = tempfile::tempdir().unwrap();
        first.save_checkpoint(dir.path()).unwrap();
        // A second save replaces the first in place.
        first.save_checkpoint(dir.path()).unwrap();
        drop(first);
        let mut second = Trainer::resume(dir.path(), tiny_data(), None).unwrap();
        while !second.done() {
            resumed.push(second.step().unwrap());
        }
        assert_eq!(
            straight, resumed,
            "the same reports as an uninterrupted run"
        );
        let other = TrainData {
            query: vec![SceneData::new(&scene(1, true))],
            support: vec![SceneData::new(&scene(3, false))],
        };
        let e = Trainer::resume(dir.path(), other, None)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("not the one this run was started on"), "{e}");
        let e = Trainer::resume(&dir.path().join("nothing"), tiny_data(), None)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("no checkpoint"), "{e}");
    }

    #[test]
    fn a_fine_tune_starts_from_the_model_without_warm_up() {
        let mut t = tiny(Objective::Traverse, 2, 7);
        while !t.done() {
            t.step().unwrap();
        }
        let weights = |m: &Model| {
            let vars = m.varmap.data().lock().unwrap();
            let mut names: Vec<_> = vars.keys().cloned().collect();
            names.sort();
            names
                .iter()
                .map(|n| {
                    vars[n]
                        .as_tensor()
                        .flatten_all()
                        .unwrap()
                        .to_vec1::<f32>()
                        .unwrap()
                })
                .collect::<Vec<_>>()
        };
        let trained = weights(&t.model);
        let mut f = Trainer::fine_tune(t.model, 3, 1e-3, tiny_data()).unwrap();
        assert_eq!(weights(&f.model), trained, "it starts where the run ended");
        assert_eq!((f.config.epochs, f.config.learning_rate), (3, 1e-3));
        let first = f.step().unwrap();
        assert!(!first.warmup && first.loss.is_finite());
        assert_eq!(first.learning_rate, 1e-3);
        assert_ne!(weights(&f.model), trained, "and moves the network");
        assert_eq!(f.total_steps(), 3 * f.steps_per_epoch());
        while !f.done() {
            assert_eq!(f.step().unwrap().reinitialised, 0, "no re-initialisation");
        }
    }

    #[test]
    fn drawing_ahead_changes_nothing_and_is_taken_inside_an_epoch() {
        let run = |prefetch: bool| {
            let config = TrainConfig {
                steps_per_epoch: 3,
                ..tiny_config(Objective::Traverse, 3, 4)
            };
            let mut t = Trainer::new(config, tiny_data()).unwrap();
            t.prefetch = prefetch;
            let mut reports = Vec::new();
            while !t.done() {
                reports.push(t.step().unwrap());
            }
            (reports, t.prefetch_taken)
        };
        let (ahead, taken) = run(true);
        let (inline, none) = run(false);
        assert_eq!(ahead, inline);
        // Each epoch's first step follows an epoch's end, which draws.
        assert_eq!((taken, none), (6, 0));
    }

    #[test]
    fn the_same_seed_gives_the_same_losses() {
        let run = |seed| {
            let mut t = tiny(Objective::Traverse, 2, seed);
            (0..4).map(|_| t.step().unwrap().loss).collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }

    #[test]
    fn patches_normalised_apart_and_together_both_train_deterministically() {
        let run = |joint_norm| {
            let config = TrainConfig {
                joint_norm,
                ..tiny_config(Objective::Traverse, 2, 5)
            };
            let mut t = Trainer::new(config, tiny_data()).unwrap();
            (0..4).map(|_| t.step().unwrap().loss).collect::<Vec<_>>()
        };
        let (apart, together) = (run(false), run(true));
        assert_eq!(apart, run(false));
        assert!(apart.iter().chain(&together).all(|l| l.is_finite()));
        // The same patches, normalised over a different batch.
        assert_ne!(apart, together);
    }

    #[test]
    fn every_objective_steps_and_reports_its_terms() {
        for objective in Objective::ALL {
            let mut t = tiny(objective, 2, 1);
            let mut reports = Vec::new();
            while !t.done() {
                reports.push(t.step().unwrap());
            }
            assert_eq!(
                reports.len(),
                4,
                "{objective:?}: 2 epochs of 2 query scenes"
            );
            assert!(reports[1].epoch_end && reports[3].epoch_end);
            assert!(
                reports
                    .iter()
                    .all(|r| r.loss.is_finite() && r.regression > 0.0)
            );
            assert_eq!(
                reports.iter().any(|r| r.unlabeled > 0.0),
                matches!(objective, Objective::TraverseNoReinit | Objective::Traverse),
                "{objective:?}"
            );
            assert_eq!(
                reports[0].warmup,
                objective.learns_bank(),
                "{objective:?}: warm-up in epoch 0"
            );
            assert!(
                reports.iter().all(|r| r.segmentation > 0.0),
                "{objective:?}: every episode has both classes in support"
            );
            assert!(!reports[2].warmup);
            assert!(
                reports[2].learning_rate < reports[0].learning_rate,
                "exponential decay"
            );
            if objective != Objective::Traverse {
                assert!(reports.iter().all(|r| r.reinitialised == 0));
            }
            assert!(t.step().is_err(), "a finished run refuses more steps");
        }
    }

    #[test]
    fn the_few_shot_baselines_train_the_network_and_keep_support_prototypes() {
        for (objective, per_class) in [(Objective::Protonet, 1), (Objective::Mpti, 8)] {
            let mut t = tiny(objective, 2, 3);
            assert_eq!(t.model.config.proxy.per_class, per_class, "{objective:?}");
            assert!(
                t.run.adam_bank.is_none(),
                "{objective:?}: no Adam on prototypes"
            );
            let before = network_values(&t);
            let bank_before = bank_values(&t);
            let first = t.step().unwrap();
            assert!(!first.warmup && first.network_steps == 1, "{objective:?}");
            assert_ne!(
                network_values(&t),
                before,
                "{objective:?}: the network learns"
            );
            assert_eq!(
                bank_values(&t),
                bank_before,
                "{objective:?}: prototypes wait for the epoch's end"
            );
            t.step().unwrap();
            let bank = bank_values(&t);
            assert_ne!(
                bank, bank_before,
                "{objective:?}: prototypes from support at the epoch's end"
            );
            let dim = t.config.backbone.embedding_dim;
            assert_eq!(bank.len(), 2 * per_class * dim);
            for row in bank.chunks_exact(dim) {
                let norm = row.iter().map(|v| v * v).sum::<f32>().sqrt();
                assert!(
                    (norm - 1.0).abs() < 1e-4,
                    "{objective:?}: unit prototypes, {norm}"
                );
            }
            // The model saved and loaded predicts through its prototypes.
            let dir = tempfile::tempdir().unwrap();
            t.model.save(dir.path()).unwrap();
            let back = Model::load(dir.path()).unwrap();
            let points = scene(9, true).positions_m;
            let a = crate::infer::predict(&t.model, &points, None).unwrap();
            let b = crate::infer::predict(&back, &points, None).unwrap();
            assert_eq!(a.margin, b.margin, "{objective:?}");
            assert!(a.margin.iter().all(|m| m.is_finite()), "{objective:?}");
        }
    }

    #[test]
    fn a_tiny_scene_is_overfitted() {
        // Two seeds: with the running statistics of training (no
        // calibration) these scored 0.81 to 0.89 in eval mode while the
        // batch-statistics accuracy was 1.
        for seed in [1, 4] {
            let mut t = tiny(Objective::Traverse, 40, seed);
            t.config.warmup_epochs = 0;
            let mut last = Vec::new();
            while !t.done() {
                last.push(t.step().unwrap().loss);
            }
            // Accuracy of whole-scene inference on the support scene.
            let support = scene(3, false);
            let pred = crate::infer::predict(&t.model, &support.positions_m, None).unwrap();
            let (mut right, mut total) = (0, 0);
            for (&p, l) in pred.positive.iter().zip(&support.labels) {
                if *l != Label::Unlabeled {
                    total += 1;
                    right += (p == (*l == Label::Positive)) as usize;
                }
            }
            let accuracy = right as f64 / total as f64;
            eprintln!(
                "seed {seed}: accuracy {accuracy} first loss {} last {}",
                last[0],
                last[last.len() - 1]
            );
            assert!(accuracy > 0.95, "seed {seed}: accuracy {accuracy}");
        }
    }

    #[test]
    fn one_query_scene_trains_an_epoch_of_steps_and_overfits() {
        // One query scene: an epoch is still the default's steps, not one.
        let config = TrainConfig {
            steps_per_epoch: TrainConfig::default().steps_per_epoch,
            warmup_epochs: 0,
            ..tiny_config(Objective::Traverse, 1, 1)
        };
        let data = TrainData {
            query: vec![SceneData::new(&scene(1, true))],
            support: vec![SceneData::new(&scene(3, false))],
        };
        let mut t = Trainer::new(config, data).unwrap();
        assert_eq!(t.steps_per_epoch(), 98);
        let mut reports = Vec::new();
        while !t.done() {
            reports.push(t.step().unwrap());
        }
        assert_eq!(reports.len(), 98);
        assert!(reports[97].epoch_end && !reports[96].epoch_end);
        let support = scene(3, false);
        let pred = crate::infer::predict(&t.model, &support.positions_m, None).unwrap();
        let labelled: Vec<(bool, bool)> = pred
            .positive
            .iter()
            .zip(&support.labels)
            .filter(|(_, l)| **l != Label::Unlabeled)
            .map(|(&p, l)| (p, *l == Label::Positive))
            .collect();
        let right = labelled.iter().filter(|(p, l)| p == l).count();
        let accuracy = right as f64 / labelled.len() as f64;
        assert!(
            accuracy > 0.95,
            "accuracy {accuracy} after one epoch of one scene"
        );
    }

    #[test]
    fn an_epoch_takes_query_scenes_in_shuffled_turns() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut turn = Vec::new();
        let order = epoch_order(3, 8, &mut turn, &mut rng);
        assert_eq!(order.len(), 8);
        for turn in order.chunks(3).take(2) {
            let mut t = turn.to_vec();
            t.sort();
            assert_eq!(t, vec![0, 1, 2], "{order:?}");
        }
        assert_eq!(turn.len(), 1, "the third turn's last scene waits");
        assert!(epoch_order(0, 5, &mut Vec::new(), &mut rng).is_empty());
        // Epochs shorter than a turn: nine epochs of 12 over 100 scenes,
        // and the first 100 steps take every scene once.
        let mut turn = Vec::new();
        let steps: Vec<usize> = (0..9)
            .flat_map(|_| epoch_order(100, 12, &mut turn, &mut rng))
            .collect();
        let mut pass = steps[..100].to_vec();
        pass.sort();
        assert_eq!(pass, (0..100).collect::<Vec<_>>());
    }

    #[test]
    fn membership_spans_epochs_and_reinitialisation_waits_for_their_end() {
        let config = TrainConfig {
            membership_epochs: 2,
            ..tiny_config(Objective::Traverse, 4, 2)
        };
        let mut t = Trainer::new(config, tiny_data()).unwrap();
        let ends = epoch_ends(&mut t);
        assert_eq!(ends.len(), 4);
        for span in ends.chunks(2) {
            let ((first, none), (second, filled)) = (span[0], span[1]);
            assert_eq!(none, 0, "no re-initialisation inside a span");
            assert!(second <= first, "members accumulate over the span");
            assert_eq!(filled, second, "the span's end fills every empty proxy");
        }
        assert!(ends.iter().any(|e| e.1 > 0), "some proxies were empty");
    }

    #[test]
    fn the_trainer_refuses_a_configuration_that_cannot_train() {
        let mut config = tiny_config(Objective::Traverse, 1, 0);
        config.patch_points = 63;
        let e = Trainer::new(config, tiny_data()).err().expect("refused");
        assert!(matches!(e, TrainError::Config(_)), "{e}");
        assert!(e.to_string().starts_with("patch_points"), "{e}");
        let mut model = tiny(Objective::Traverse, 1, 0).model;
        model.config.grid_m = f32::NAN;
        let e = Trainer::fine_tune(model, 1, 1e-3, tiny_data())
            .err()
            .expect("refused");
        assert!(e.to_string().starts_with("grid_m"), "{e}");
    }

    #[test]
    fn a_fine_tune_keeps_the_running_statistics_and_a_fresh_run_moves_them() {
        let mut t = tiny(Objective::Traverse, 1, 4);
        while !t.done() {
            t.step().unwrap();
        }
        let trained = t.running_statistics().unwrap();
        t.model.config.fine_tune_keeps_norms = true;
        let mut tune = Trainer::fine_tune(t.model, 1, 1e-3, tiny_data()).unwrap();
        assert!(tune.config.fine_tune);
        let weights = |t: &Trainer| -> Vec<f32> {
            t.network_vars()
                .iter()
                .flat_map(|v| v.flatten_all().unwrap().to_vec1::<f32>().unwrap())
                .collect()
        };
        let before_weights = weights(&tune);
        while !tune.done() {
            tune.step().unwrap();
        }
        assert_eq!(
            tune.running_statistics().unwrap(),
            trained,
            "statistics kept"
        );
        assert_ne!(before_weights, weights(&tune), "the weights still learn");
        // By default it recalibrates them; a fresh run clears the flag.
        let mut model = tune.model;
        model.config.fine_tune_keeps_norms = false;
        let mut again = Trainer::fine_tune(model, 1, 1e-3, tiny_data()).unwrap();
        while !again.done() {
            again.step().unwrap();
        }
        assert_ne!(again.running_statistics().unwrap(), trained);
        let fresh = Trainer::new(again.model.config.clone(), tiny_data()).unwrap();
        assert!(!fresh.config.fine_tune);
    }

    #[test]
    fn a_fine_tune_calibrates_on_patches_wherever_its_few_strokes_lie() {
        // One support scene, two strokes' worth of labels at one end or the other.
        let stroked = |at: usize| {
            let mut s = scene(3, false);
            s.labels.iter_mut().for_each(|l| *l = Label::Unlabeled);
            let n = s.len();
            for i in [at, (at + 1) % n] {
                s.labels[i] = if i == at {
                    Label::Positive
                } else {
                    Label::Negative
                };
            }
            TrainData {
                query: tiny_data().query,
                support: vec![SceneData::new(&s)],
            }
        };
        let statistics = |at: usize, fine_tune: bool| {
            let m = tiny(Objective::Traverse, 1, 4).model;
            let mut t = Trainer::fine_tune(m, 1, 1e-3, stroked(at)).unwrap();
            t.config.fine_tune = fine_tune;
            t.calibrate_norms_on(4, 9).unwrap();
            t.running_statistics().unwrap()
        };
        let n = scene(3, false).len();
        assert_eq!(
            statistics(0, true),
            statistics(n / 2, true),
            "a fine-tune's statistics do not follow its strokes"
        );
        assert_ne!(
            statistics(0, false),
            statistics(n / 2, false),
            "a training run's support patches are balanced on its labels"
        );
    }

    #[test]
    fn the_epochs_last_steps_average_the_running_statistics_equally() {
        let mut t = tiny(Objective::Traverse, 2, 1);
        t.run.order = vec![0; 6];
        let momentum = |t: &Trainer, part, parts| match t.train_norm(part, parts) {
            Norm::Batch { momentum } => momentum,
            Norm::Running => f64::NAN,
        };
        // A window longer than the epoch: its first step restarts the mean.
        t.config.norm_calibration_steps = 16;
        t.run.position = 0;
        assert_eq!(momentum(&t, 0, 1), 1.0);
        t.run.position = 2;
        assert_eq!(momentum(&t, 0, 1), 1.0 / 3.0);
        // The last two steps of six; patches apart count one forward each.
        t.config.norm_calibration_steps = 2;
        t.run.position = 3;
        assert_eq!(momentum(&t, 0, 1), 0.1, "the running average before");
        t.run.position = 4;
        assert_eq!(momentum(&t, 0, 1), 1.0);
        t.run.position = 5;
        assert_eq!(
            (momentum(&t, 0, 2), momentum(&t, 1, 2)),
            (1.0 / 3.0, 1.0 / 4.0)
        );
        t.config.norm_calibration_steps = 0;
        assert_eq!(momentum(&t, 0, 1), 0.1);
    }

    #[test]
    fn reinitialisation_comes_once_a_pass_over_the_query_scenes() {
        // Two query scenes, one episode an epoch: a pass is two epochs.
        let config = TrainConfig {
            steps_per_epoch: 1,
            proxy: crate::bank::proxy::ProxyConfig {
                per_class: 32,
                ..Default::default()
            },
            ..tiny_config(Objective::Traverse, 6, 5)
        };
        assert_eq!(config.membership_epochs, 0, "a pass by default");
        let mut t = Trainer::new(config, tiny_data()).unwrap();
        let ends = epoch_ends(&mut t);
        assert_eq!(ends.len(), 6);
        let events: Vec<usize> = (0..6).filter(|&e| ends[e].1 > 0).collect();
        assert_eq!(
            events,
            vec![1, 3, 5],
            "re-initialised at each pass's end: {ends:?}"
        );
    }

    /// Every variable of the model but the bank, by name.
    fn weights_but_the_bank(t: &Trainer) -> Vec<(String, Vec<f32>)> {
        let vars = t.model.varmap.data().lock().unwrap();
        let mut out: Vec<(String, Vec<f32>)> = vars
            .iter()
            .filter(|(name, _)| !name.starts_with("bank"))
            .map(|(name, v)| (name.clone(), v.flatten_all().unwrap().to_vec1().unwrap()))
            .collect();
        out.sort_by(|a, b| a.0.cmp(&b.0));
        out
    }

    fn moved(r: [reinit::ClassReinit; 2]) -> usize {
        r.iter().map(|c| c.moved.len()).sum()
    }

    #[test]
    fn reinitialisation_moves_only_empty_proxies_on_either_statistics() {
        for batch_stats in [true, false] {
            let config = TrainConfig {
                reinit_batch_stats: batch_stats,
                reinit_bank_scale: false,
                ..tiny_config(Objective::Traverse, 2, 4)
            };
            let mut t = Trainer::new(config, tiny_data()).unwrap();
            while !t.done() {
                t.step().unwrap();
            }
            let (before, weights) = (bank_values(&t), weights_but_the_bank(&t));
            // Half the proxies marked empty, the other half kept.
            let n = t.run.counts.len();
            t.run.counts = (0..n).map(|i| (i % 2) as u64).collect();
            assert_eq!(moved(t.reinitialise().unwrap()), n / 2);
            let after = bank_values(&t);
            let dim = before.len() / n;
            for i in 0..n {
                let (b, a) = (
                    &before[i * dim..(i + 1) * dim],
                    &after[i * dim..(i + 1) * dim],
                );
                if i % 2 == 1 {
                    assert_eq!(a, b, "proxy {i} had members and stays");
                } else {
                    assert_ne!(a, b, "empty proxy {i} moves");
                    let norm: f32 = a.iter().map(|v| v * v).sum::<f32>().sqrt();
                    assert!(
                        (norm - 1.0).abs() < 1e-4,
                        "a re-initialised proxy is a unit vector"
                    );
                }
            }
            assert!(
                weights == weights_but_the_bank(&t),
                "embedding the support data (batch statistics: {batch_stats}) changes no weight and no running statistic"
            );
        }
    }

    #[test]
    fn a_healthy_reinitialisation_resets_moments_and_keeps_the_bank_scale() {
        let config = TrainConfig {
            reinit_share_centres: true,
            reinit_bank_scale: true,
            reinit_reset_moments: true,
            ..tiny_config(Objective::Traverse, 2, 4)
        };
        let mut t = Trainer::new(config, tiny_data()).unwrap();
        while !t.done() {
            t.step().unwrap();
        }
        let before = bank_values(&t);
        let weights = weights_but_the_bank(&t);
        let moments = |t: &Trainer| -> Vec<Vec<f32>> {
            let state = t.run.adam_bank.as_ref().unwrap().state("bank");
            ["bank.m.bank.proxies", "bank.v.bank.proxies"]
                .iter()
                .map(|k| state[*k].flatten_all().unwrap().to_vec1().unwrap())
                .collect()
        };
        let moments_before = moments(&t);
        let n = t.run.counts.len();
        t.run.counts = (0..n).map(|i| (i % 2) as u64).collect();
        assert_eq!(moved(t.reinitialise().unwrap()), n / 2);
        let (after, moments_after) = (bank_values(&t), moments(&t));
        let dim = before.len() / n;
        let norm = |v: &[f32]| v.iter().map(|x| x * x).sum::<f32>().sqrt();
        for class in 0..2 {
            let ids = class * n / 2..(class + 1) * n / 2;
            let kept: Vec<f32> = ids
                .clone()
                .filter(|i| i % 2 == 1)
                .map(|i| norm(&before[i * dim..(i + 1) * dim]))
                .collect();
            let scale = kept.iter().sum::<f32>() / kept.len() as f32;
            for i in ids {
                let row = i * dim..(i + 1) * dim;
                if i % 2 == 1 {
                    assert_eq!(&after[row.clone()], &before[row.clone()], "proxy {i} stays");
                    for m in 0..2 {
                        assert_eq!(
                            &moments_after[m][row.clone()],
                            &moments_before[m][row.clone()]
                        );
                    }
                } else {
                    assert!(
                        (norm(&after[row.clone()]) - scale).abs() < 1e-3 * scale,
                        "proxy {i} at the bank's scale {scale}"
                    );
                    for moment in &moments_after {
                        assert!(moment[row.clone()].iter().all(|&v| v == 0.0));
                    }
                }
            }
        }
        assert!(weights == weights_but_the_bank(&t), "no other weight moves");
    }

    #[test]
    fn no_reinitialisation_in_the_last_epochs_and_proxies_learn_faster() {
        let config = TrainConfig {
            membership_epochs: 1,
            reinit_stop_epochs: 2,
            proxy_learning_rate_factor: 10.0,
            ..tiny_config(Objective::Traverse, 4, 4)
        };
        let mut t = Trainer::new(config, tiny_data()).unwrap();
        assert_eq!(
            t.run.adam_bank.as_ref().unwrap().learning_rate,
            10.0 * t.run.adam_network.learning_rate
        );
        let reinit_by_epoch = epoch_ends(&mut t);
        assert_eq!(reinit_by_epoch.len(), 4);
        for &(empty, reinit) in &reinit_by_epoch[..2] {
            assert_eq!(reinit, empty, "before the last epochs: {reinit_by_epoch:?}");
        }
        for &(empty, reinit) in &reinit_by_epoch[2..] {
            assert!(
                empty > 0 && reinit == 0,
                "the last two epochs: {reinit_by_epoch:?}"
            );
        }
        assert!(
            (t.run.adam_bank.as_ref().unwrap().learning_rate
                - 10.0 * t.run.adam_network.learning_rate)
                .abs()
                < 1e-15,
            "the factor holds through the decay"
        );
    }

    /// Runs `t` to its end; (empty, re-initialised) proxies at each epoch's end.
    fn epoch_ends(t: &mut Trainer) -> Vec<(usize, usize)> {
        let mut ends = Vec::new();
        while !t.done() {
            let r = t.step().unwrap();
            if r.epoch_end {
                ends.push((r.empty_proxies, r.reinitialised));
            }
        }
        ends
    }

    fn bank_values(t: &Trainer) -> Vec<f32> {
        let bank = t.bank_var.as_ref().unwrap().as_tensor();
        bank.flatten_all().unwrap().to_vec1().unwrap()
    }

    fn network_values(t: &Trainer) -> Vec<Vec<f32>> {
        t.network_vars()
            .iter()
            .map(|v| v.as_tensor().flatten_all().unwrap().to_vec1().unwrap())
            .collect()
    }

    #[test]
    fn warmup_moves_only_the_proxies() {
        let mut t = tiny(Objective::Proxy, 2, 3);
        let before = network_values(&t);
        let proxies_before = bank_values(&t);
        t.step().unwrap();
        let after = network_values(&t);
        let proxies_after = bank_values(&t);
        assert_eq!(before, after, "backbone and heads frozen during warm-up");
        assert_ne!(proxies_before, proxies_after);
    }

    #[test]
    fn the_distinct_counts_a_report_gives_are_the_weights() {
        // Many proxies for two small scenes (some stay empty); none moved
        // in the last epoch.
        let mut config = TrainConfig {
            reinit_stop_epochs: 1,
            ..tiny_config(Objective::Traverse, 3, 5)
        };
        config.proxy.per_class = 32;
        let mut t = Trainer::new(config, tiny_data()).unwrap();
        let (mut checked_reinit, mut checked_end) = (false, false);
        while !t.done() {
            let before = bank_values(&t);
            let r = t.step().unwrap();
            if !r.epoch_end {
                continue;
            }
            let k = t.config.proxy.per_class;
            let now = bank_health(&bank_values(&t), k, t.config.proxy.dim, None);
            if let Some(after) = r.bank_after_reinit {
                assert!(r.reinitialised > 0);
                assert_eq!(
                    (after.positive.distinct, after.negative.distinct),
                    (now.positive.distinct, now.negative.distinct)
                );
                assert!(r.reinit_lost_distinct().is_empty(), "{r:?}");
                checked_reinit = true;
            } else {
                let bank = r.bank.unwrap();
                assert_eq!(
                    (bank.positive.distinct, bank.negative.distinct),
                    (now.positive.distinct, now.negative.distinct)
                );
                assert_ne!(before, bank_values(&t), "the bank trained");
                checked_end = true;
            }
        }
        assert!(
            checked_reinit && checked_end,
            "{checked_reinit} {checked_end}"
        );
    }

    #[test]
    fn equal_budgets_train_the_network_the_same_steps() {
        let steps = |objective: Objective, on_top: bool| {
            let config = TrainConfig {
                warmup_on_top: on_top,
                ..tiny_config(objective, 3, 2)
            };
            let mut t = Trainer::new(config, tiny_data()).unwrap();
            let mut reports = Vec::new();
            while !t.done() {
                reports.push(t.step().unwrap());
            }
            let last = reports.last().unwrap();
            assert_eq!(last.network_steps, t.network_steps());
            assert_eq!(
                last.network_steps,
                reports.iter().filter(|r| !r.warmup).count()
            );
            // The network's rate: the schedule's, from its first trained step.
            let rates: Vec<f64> = reports
                .iter()
                .filter(|r| !r.warmup)
                .map(|r| r.learning_rate)
                .collect();
            (reports.len(), last.network_steps, rates)
        };
        // Two query scenes: two steps an epoch, one epoch of warm-up.
        let supervised = steps(Objective::Supervised, false);
        assert_eq!(supervised, steps(Objective::Supervised, true));
        assert_eq!((supervised.0, supervised.1), (6, 6));
        for objective in [Objective::Proxy, Objective::Traverse] {
            let paper = steps(objective, false);
            assert_eq!(
                (paper.0, paper.1),
                (6, 4),
                "{objective:?}: the paper's protocol"
            );
            let equal = steps(objective, true);
            assert_eq!((equal.0, equal.1), (8, 6), "{objective:?}: warm-up on top");
            assert_eq!(equal.2, supervised.2, "{objective:?}: the same rates");
        }
    }
}
