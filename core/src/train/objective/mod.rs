//! The objectives, one home each: the segmentation head an objective
//! trains, its loss terms for one episode, and its part of an epoch's end.
//! The trainer, the model and inference ask [`Objective::family`] and never
//! which objective they run; adding one is a variant here and a file.
//!
//! - `supervised`: the BCE head `g` ([`supervised`]);
//! - `proxy`, `traverse-no-reinit`, `traverse`: the proxy bank with
//!   SoftTriple, the unlabelled loss and re-initialisation ([`metric`]);
//! - `protonet`, `mpti`: the few-shot baselines, prototypes from support
//!   ([`protonet`], [`mpti`]).

mod fewshot;
mod metric;
mod mpti;
mod protonet;
mod supervised;

use candle_core::{Result, Tensor};
use serde::{Deserialize, Serialize};

use crate::bank::proxy::ProxyBank;
use crate::bank::reinit::ClassReinit;
use crate::fewshot::FewShotConfig;
use crate::model::Head;
use crate::scene::Label;

/// The objectives of the paper's tables, by name: its method and ablation,
/// and the few-shot baselines it compares against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// Regression + BCE on query positives, BCE on support.
    Supervised,
    /// Regression + SoftTriple on query positives, SoftTriple on support.
    Proxy,
    /// `proxy` plus the unlabeled query loss, no re-initialisation.
    TraverseNoReinit,
    /// The method: `proxy` plus the unlabeled query loss, with re-initialisation.
    Traverse,
    /// Regression + ProtoNet: one prototype a class, the mean of the
    /// episode's support embeddings; scaled cosine and cross-entropy over
    /// query positives and support.
    Protonet,
    /// Regression + MPTI: prototypes by farthest-point sampling of the
    /// episode's support embeddings, labels propagated over a kNN graph of
    /// prototypes and points; cross-entropy over query positives and support.
    Mpti,
}

impl Objective {
    pub const ALL: [Objective; 6] = [
        Objective::Supervised,
        Objective::Proxy,
        Objective::TraverseNoReinit,
        Objective::Traverse,
        Objective::Protonet,
        Objective::Mpti,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Objective::Supervised => "supervised",
            Objective::Proxy => "proxy",
            Objective::TraverseNoReinit => "traverse-no-reinit",
            Objective::Traverse => "traverse",
            Objective::Protonet => "protonet",
            Objective::Mpti => "mpti",
        }
    }

    pub fn from_name(name: &str) -> Option<Objective> {
        Objective::ALL.into_iter().find(|o| o.name() == name)
    }

    /// What the objective does; the one place that tells them apart.
    pub(crate) fn family(self) -> &'static dyn Family {
        match self {
            Objective::Supervised => &supervised::Supervised,
            Objective::Proxy => &metric::PROXY,
            Objective::TraverseNoReinit => &metric::TRAVERSE_NO_REINIT,
            Objective::Traverse => &metric::TRAVERSE,
            Objective::Protonet => &protonet::Protonet,
            Objective::Mpti => &mpti::Mpti,
        }
    }

    /// Whether Adam trains the bank, and so a warm-up may train it alone.
    pub fn learns_bank(self) -> bool {
        self.family().learns_bank()
    }

    /// The proxies (or prototypes) a class the model keeps of `configured`
    /// (ProtoNet keeps one); `configured` where it has no bank, as the
    /// experiments' records name the run.
    pub fn proxies_per_class(self, configured: usize) -> usize {
        match self.family().head(configured) {
            HeadKind::Bank { per_class } => per_class,
            HeadKind::Classifier => configured,
        }
    }
}

/// The segmentation head `g`: a proxy bank (the metric objectives; the
/// few-shot baselines keep their support prototypes there) or a BCE
/// classifier (`supervised`).
pub enum Segmenter {
    Bank(ProxyBank),
    Classifier(Head),
}

/// The head an objective's model carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum HeadKind {
    Classifier,
    Bank { per_class: usize },
}

/// One episode as the loss sees it: both patches' embeddings (rows in the
/// pyramid's order) and which rows count for what.
pub(crate) struct Episode<'a> {
    pub segmenter: &'a Segmenter,
    pub emb_q: &'a Tensor,
    pub emb_s: &'a Tensor,
    /// Query rows labelled positive (the robot's track).
    pub q_pos: &'a [u32],
    /// Query rows without a label.
    pub q_unl: &'a [u32],
    /// Support rows with a label.
    pub s_lab: &'a [u32],
    /// The support patch's label a row.
    pub s_labels: &'a [Label],
    pub fewshot: &'a FewShotConfig,
    /// Prototypes a class (MPTI's clusters).
    pub per_class: usize,
}

impl Episode<'_> {
    /// 1 a support row labelled positive, else 0.
    fn support_targets(&self) -> Result<Tensor> {
        let y: Vec<f32> = self
            .s_labels
            .iter()
            .map(|&l| (l == Label::Positive) as u8 as f32)
            .collect();
        Tensor::from_vec(y, self.s_labels.len(), self.emb_s.device())
    }

    /// 1 a query row: the query's labelled points are all positive.
    fn query_targets(&self) -> Result<Tensor> {
        Tensor::ones(
            self.emb_q.dim(0)?,
            candle_core::DType::F32,
            self.emb_q.device(),
        )
    }

    fn bank(&self) -> Result<&ProxyBank> {
        match self.segmenter {
            Segmenter::Bank(bank) => Ok(bank),
            Segmenter::Classifier(_) => candle_core::bail!("this objective needs a proxy bank"),
        }
    }
}

/// An episode's segmentation terms (scalars), beside `Lreg`.
pub(crate) struct Terms {
    pub segmentation: Tensor,
    /// `Lu` over the unlabelled query points.
    pub unlabeled: Tensor,
    pub regulariser: Tensor,
}

/// What an objective may do to the run at an epoch's end; the trainer
/// does the work.
pub(crate) trait EpochEnd {
    /// The epoch ends a span of membership counting (a pass over the
    /// query scenes, or `membership_epochs`).
    fn span_end(&self) -> bool;
    /// The run is in its last epochs, where the bank settles.
    fn settling(&self) -> bool;
    /// Proxies no point took this span.
    fn empty_proxies(&self) -> usize;
    /// Moves the empty proxies to draws of EM fitted on the support set.
    fn reinitialise_empty(&mut self) -> Result<[ClassReinit; 2]>;
    /// The support set's labelled embeddings by class (positive first),
    /// embedded as inference embeds them.
    fn support_embeddings(&mut self) -> Result<[Vec<f32>; 2]>;
    /// The bank's rows as they are, and setting them.
    fn bank_rows(&self) -> Result<Vec<f32>>;
    fn set_bank_rows(&mut self, rows: Vec<f32>) -> Result<()>;
    fn embedding_dim(&self) -> usize;
    fn per_class(&self) -> usize;
}

/// One family of objectives.
pub(crate) trait Family: Sync {
    /// The head the model carries, given the proxies a class configured.
    fn head(&self, per_class: usize) -> HeadKind;

    /// Whether Adam trains the bank.
    fn learns_bank(&self) -> bool {
        false
    }

    /// The segmentation terms of one episode; adds each point's nearest
    /// proxy to `counts` where the objective has a bank.
    fn episode(&self, e: &Episode<'_>, counts: &mut [u64]) -> Result<Terms>;

    /// The objective's part of an epoch's end; the proxies it moved, if any.
    fn epoch_end(&self, _run: &mut dyn EpochEnd) -> Result<Option<[ClassReinit; 2]>> {
        Ok(None)
    }

    /// Whether its epoch's end may re-initialise proxies from the support
    /// set's embeddings (so the steps keep theirs for it).
    fn epoch_end_embeds_support(&self) -> bool {
        false
    }

    /// Whether inference propagates labels from the bank's rows, normalised
    /// (MPTI's prototypes), rather than reading the bank's similarities.
    fn propagates_from_bank(&self) -> bool {
        false
    }
}

/// A scalar zero on `like`'s device.
fn zero(like: &Tensor) -> Result<Tensor> {
    Tensor::zeros((), candle_core::DType::F32, like.device())
}

/// Adds each labelled or pseudo-labelled point's nearest proxy to `counts`:
/// every query row (all positive or unlabelled) and the labelled support.
fn count_members(e: &Episode<'_>, lq: &Tensor, ls: &Tensor, counts: &mut [u64]) -> Result<()> {
    use crate::bank::proxy::{membership, nearest_proxy};
    let counts_q = membership(&nearest_proxy(lq)?, counts.len());
    let nearest_s = nearest_proxy(ls)?;
    for (c, q) in counts.iter_mut().zip(counts_q) {
        *c += q;
    }
    for &i in e.s_lab {
        counts[nearest_s[i as usize] as usize] += 1;
    }
    Ok(())
}
