//! Whole-scene inference: the scene is grid sub-sampled as in training,
//! patches cover every sub-sampled point, each point's margin and
//! traversability are the votes of every patch that held it, weighted by
//! nearness to the patch centre (its proxy is that of the nearest centre),
//! and every original point takes the prediction of its nearest
//! sub-sampled point.

use candle_core::{Result, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::fewshot::mpti_margin;
use crate::model::{FusedBank, FusedNet, input_rows};
use crate::spacing::{Resampling, subsample_for};
use crate::spatial::{
    Pyramid, SceneRows, local_order, nearest_coherent, patch, patch_neighbours, shuffled, tree,
};
use crate::train::{Model, Segmenter};

/// Per-point outputs of a model on one scene (plain data for the CLI, the
/// app and Rerun).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Prediction {
    /// `s`: segmented traversable.
    pub positive: Vec<bool>,
    /// `t = h(x)` in [0, 1].
    pub traversability: Vec<f32>,
    /// `T = t * s`.
    pub masked: Vec<f32>,
    /// `S_pos - S_neg` (the supervised baseline: the logit of `g`).
    pub margin: Vec<f32>,
    /// The most similar of the 2K proxies (`0..K` positive); -1 without a bank.
    pub proxy: Vec<i32>,
    /// Each point's unit embedding, quantised to `i8` (x 127), `embedding_dim`
    /// values a point; empty unless asked for ([`Watch::embeddings`]).
    pub embedding: Vec<i8>,
    pub embedding_dim: usize,
    /// Patches the scene took.
    pub patches: usize,
    /// Points after grid sub-sampling.
    pub subsampled: usize,
    /// The grid the scene was sub-sampled at, and the spacing that gave
    /// (0 where the model recorded none to bring the scene to).
    pub resampling: Resampling,
}

impl Prediction {
    fn filled(n: usize) -> Prediction {
        Prediction {
            positive: vec![false; n],
            traversability: vec![f32::NAN; n],
            masked: vec![f32::NAN; n],
            margin: vec![f32::NAN; n],
            proxy: vec![-1; n],
            embedding: Vec::new(),
            embedding_dim: 0,
            patches: 0,
            subsampled: n,
            resampling: Resampling::default(),
        }
    }

    pub fn len(&self) -> usize {
        self.positive.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positive.is_empty()
    }

    /// Point `i`'s quantised unit embedding (empty when none were kept).
    pub fn embedding_of(&self, i: usize) -> &[i8] {
        let d = self.embedding_dim;
        self.embedding.get(i * d..(i + 1) * d).unwrap_or(&[])
    }

    fn gather(&self, from: &[u32]) -> Prediction {
        let pick = |v: &[f32]| from.iter().map(|&i| v[i as usize]).collect();
        Prediction {
            positive: from.iter().map(|&i| self.positive[i as usize]).collect(),
            traversability: pick(&self.traversability),
            masked: pick(&self.masked),
            margin: pick(&self.margin),
            proxy: from.iter().map(|&i| self.proxy[i as usize]).collect(),
            embedding: from
                .iter()
                .flat_map(|&i| self.embedding_of(i as usize).iter().copied())
                .collect(),
            embedding_dim: self.embedding_dim,
            patches: self.patches,
            subsampled: self.subsampled,
            resampling: self.resampling,
        }
    }
}

/// Patches run in parallel, each op of a patch as one task (its neighbour
/// queries still in parallel): 16 at once kept both cores busier than 4
/// (3 % faster on the 4M-point benchmark).
const PATCHES_AT_ONCE: usize = 16;

/// One patch's outputs, in the order of its points.
struct PatchOutput {
    traversability: Vec<f32>,
    margin: Vec<f32>,
    proxy: Vec<i32>,
    /// Quantised unit embeddings, when kept.
    embedding: Vec<i8>,
}

/// What a caller of [`predict_with`] watches and asks for.
pub struct Watch<'a> {
    /// Keep each point's embedding (`d` bytes a point).
    pub embeddings: bool,
    /// Called after each batch of patches with (patches done, patches in
    /// all); `false` cancels.
    pub progress: &'a mut dyn FnMut(usize, usize) -> bool,
}

/// A unit vector as `i8` (x 127): a quarter of the memory, cosines to 1 %.
fn quantise(e: &[f32], out: &mut Vec<i8>) {
    let norm = e.iter().map(|v| v * v).sum::<f32>().sqrt().max(1e-12);
    out.extend(e.iter().map(|v| (v / norm * 127.0).round() as i8));
}

/// What segments a patch beside the network: the fused bank, when the
/// model has one, and MPTI's prototypes to propagate labels from.
#[derive(Clone, Copy)]
struct Bank<'a> {
    fused: Option<&'a FusedBank>,
    prototypes: Option<&'a [f32]>,
}

/// One patch to run: its points about its centre, their indices in the
/// sub-sampled scene, their intensities, and the shuffle of its pyramid.
struct PatchPoints<'a> {
    local: &'a [[f32; 3]],
    members: &'a [u32],
    intensity: Option<&'a [f32]>,
    order: Vec<u32>,
}

fn run_patch(
    model: &Model,
    net: &FusedNet,
    segmenter: Bank<'_>,
    patch: PatchPoints<'_>,
    rows: &SceneRows,
    keep_embeddings: bool,
) -> Result<PatchOutput> {
    let ratios = &model.config.backbone.ratios;
    let (points, intensity) = (patch.local, patch.intensity);
    // The first layer's neighbourhoods mostly from the scene's own table.
    let order = local_order(points, ratios, patch.order);
    let first: Vec<[f32; 3]> = order.iter().map(|&j| points[j as usize]).collect();
    let members: Vec<u32> = order.iter().map(|&j| patch.members[j as usize]).collect();
    let neighbours = patch_neighbours(rows, &members, &first);
    let pyramid = Pyramid::with_first_neighbours(first, ratios, order, neighbours);
    let features = input_rows(
        &pyramid.layers[0].points,
        &pyramid.order,
        intensity,
        model.config.backbone.input_channels,
    )?;
    let d = model.config.backbone.embedding_dim;
    let (emb, t) = net.forward(&features, &pyramid)?;
    let Bank {
        fused: fused_bank,
        prototypes,
    } = segmenter;
    // `fused_bank` is the model's bank, when it has one.
    let (margin, proxy) = match (fused_bank, &model.segmenter) {
        (Some(bank), _) => {
            let (mut margin, proxy) = bank.margin_and_nearest(&emb)?;
            // MPTI: labels propagated from its prototypes to the patch.
            if let Some(prototypes) = prototypes {
                margin = mpti_margin(prototypes, &emb, d, &model.config.fewshot.propagation)?;
            }
            (margin, proxy.into_iter().map(|p| p as i32).collect())
        }
        (None, Segmenter::Classifier(g)) => {
            let emb = Tensor::from_vec(emb.clone(), (points.len(), d), &model.device)?;
            (
                g.logit(&emb)?.flatten_all()?.to_vec1::<f32>()?,
                vec![-1; points.len()],
            )
        }
        (None, Segmenter::Bank(_)) => candle_core::bail!("the fused bank is missing"),
    };
    // Back from the pyramid's shuffled order to the patch's.
    let mut out = PatchOutput {
        traversability: vec![0.0; points.len()],
        margin: vec![0.0; points.len()],
        proxy: vec![-1; points.len()],
        embedding: Vec::new(),
    };
    let mut row_of = vec![0; points.len()];
    for (j, &i) in pyramid.order.iter().enumerate() {
        let i = i as usize;
        out.traversability[i] = t[j];
        out.margin[i] = margin[j];
        out.proxy[i] = proxy[j];
        row_of[i] = j;
    }
    if keep_embeddings {
        out.embedding.reserve(points.len() * d);
        for &j in &row_of {
            quantise(&emb[j * d..(j + 1) * d], &mut out.embedding);
        }
    }
    Ok(out)
}

/// Predicts every point of a scene (`intensity` per point, used when the
/// model takes it). Deterministic: the random down-sampling inside each
/// patch draws from a fixed seed.
pub fn predict(
    model: &Model,
    positions: &[[f32; 3]],
    intensity: Option<&[f32]>,
) -> Result<Prediction> {
    let mut go_on = |_: usize, _: usize| true;
    let watch = Watch {
        embeddings: false,
        progress: &mut go_on,
    };
    Ok(predict_with(model, positions, intensity, watch)?.unwrap_or_default())
}

/// [`predict`], reporting progress and cancellable (`None` when cancelled),
/// with each point's embedding when asked.
pub fn predict_with(
    model: &Model,
    positions: &[[f32; 3]],
    intensity: Option<&[f32]>,
    watch: Watch<'_>,
) -> Result<Option<Prediction>> {
    // A scene the model cannot read fails before the work, not after it.
    input_rows(&[], &[], intensity, model.config.backbone.input_channels)?;
    // A scene denser than the model's spacing is sub-sampled to it.
    let c = &model.config;
    let (resampling, kept) = subsample_for(positions, c.grid_m, c.point_spacing_m, c.resample_by);
    let sub: Vec<[f32; 3]> = match &kept {
        Some(k) => k.iter().map(|&i| positions[i as usize]).collect(),
        None => positions.to_vec(),
    };
    let sub_intensity: Option<Vec<f32>> = intensity.map(|v| match &kept {
        Some(k) => k.iter().map(|&i| v[i as usize]).collect(),
        None => v.to_vec(),
    });
    let mut pred = Prediction::filled(sub.len());
    pred.resampling = resampling;
    if sub.is_empty() {
        return Ok(Some(pred));
    }
    let d = model.config.backbone.embedding_dim;
    if watch.embeddings {
        pred.embedding_dim = d;
        pred.embedding = vec![0; sub.len() * d];
    }
    let (net, fused_bank) = model.fused()?;
    // Patches run in parallel, so each op runs as one task.
    let (net, fused_bank) = (net.unsplit(), fused_bank.map(FusedBank::unsplit));
    let prototypes = match model.bank() {
        Some(bank) if model.config.objective.family().propagates_from_bank() => {
            Some(bank.normalized()?.flatten_all()?.to_vec1::<f32>()?)
        }
        _ => None,
    };
    let sub_tree = tree(&sub);
    let rows = SceneRows::new(&sub_tree, &sub);
    let n = model.config.patch_points.min(sub.len()).max(1);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    // Seeds in scene order (scenes are spatially ordered): each seed is the
    // next point no patch has covered yet. (A tiling of seeds sized to the
    // patch radius needed 30 % fewer patches but lost 0.04 mIoU on the
    // sample eval scenes: app/docs/BENCHMARKS.md.) Which points a patch takes does
    // not depend on the network, so the patches (and the shuffles of their
    // random down-sampling, drawn in patch order) are planned first and run
    // a few at a time.
    let mut covered = vec![false; sub.len()];
    let mut plans: Vec<(usize, Vec<u32>, Vec<u32>)> = Vec::new();
    let mut next = 0;
    loop {
        while next < sub.len() && covered[next] {
            next += 1;
        }
        if next == sub.len() {
            break;
        }
        let indices = patch(&sub_tree, sub[next], n);
        for &i in &indices {
            covered[i as usize] = true;
        }
        covered[next] = true;
        let order = shuffled(indices.len(), &mut rng);
        plans.push((next, indices, order));
    }
    let run = |(seed, indices, order): &(usize, Vec<u32>, Vec<u32>)| -> Result<(Vec<[f32; 3]>, PatchOutput)> {
        let centre = sub[*seed];
        let local: Vec<[f32; 3]> = indices
            .iter()
            .map(|&i| {
                let p = sub[i as usize];
                [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]]
            })
            .collect();
        let patch_intensity: Option<Vec<f32>> = sub_intensity
            .as_ref()
            .map(|v| indices.iter().map(|&i| v[i as usize]).collect());
        let out = run_patch(
            model,
            &net,
            Bank {
                fused: fused_bank.as_ref(),
                prototypes: prototypes.as_deref(),
            },
            PatchPoints {
                local: &local,
                members: indices,
                intensity: patch_intensity.as_deref(),
                order: order.clone(),
            },
            &rows,
            watch.embeddings,
        )?;
        Ok((local, out))
    };
    let mut best = vec![f32::INFINITY; sub.len()];
    // Weighted votes: margin, traversability, weight; summed in patch order.
    let mut votes = vec![[0.0f32; 3]; sub.len()];
    let total = plans.len();
    for batch in plans.chunks(PATCHES_AT_ONCE) {
        let outputs: Vec<Result<(Vec<[f32; 3]>, PatchOutput)>> =
            batch.par_iter().map(run).collect();
        for ((seed, indices, _), output) in batch.iter().zip(outputs) {
            let (local, out) = output?;
            pred.patches += 1;
            // A point's vote weighs more the nearer it lies to the patch centre
            // (more of its context is inside the patch).
            let r2 = local
                .iter()
                .map(|q| q.iter().map(|v| v * v).sum::<f32>())
                .fold(1e-6f32, f32::max);
            for (j, &i) in indices.iter().enumerate() {
                let i = i as usize;
                let d2 = local[j].iter().map(|v| v * v).sum::<f32>();
                let w = (1.0 - d2 / r2).max(0.02);
                votes[i][0] += w * out.margin[j];
                votes[i][1] += w * out.traversability[j];
                votes[i][2] += w;
                if d2 < best[i] {
                    best[i] = d2;
                    pred.proxy[i] = out.proxy[j];
                    if !out.embedding.is_empty() {
                        pred.embedding[i * d..(i + 1) * d]
                            .copy_from_slice(&out.embedding[j * d..(j + 1) * d]);
                    }
                }
            }
            // More than `n` points at the seed's spot: it takes its twin's output.
            let seed = *seed;
            if !best[seed].is_finite() {
                let twin = indices[0] as usize;
                best[seed] = 0.0;
                votes[seed] = votes[twin];
                pred.proxy[seed] = pred.proxy[twin];
                if !pred.embedding.is_empty() {
                    pred.embedding
                        .copy_within(twin * d..(twin + 1) * d, seed * d);
                }
            }
        }
        if !(watch.progress)(pred.patches, total) {
            return Ok(None);
        }
    }
    for (i, &[margin, t, w]) in votes.iter().enumerate() {
        pred.margin[i] = margin / w;
        pred.traversability[i] = t / w;
        pred.positive[i] = pred.margin[i] > 0.0;
        pred.masked[i] = if pred.positive[i] {
            pred.traversability[i]
        } else {
            0.0
        };
    }
    Ok(Some(match kept {
        Some(_) => {
            let from = nearest_coherent(&sub_tree, &sub, &rows, positions);
            pred.gather(&from)
        }
        None => pred,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::Model;
    use crate::train::TrainConfig;
    use crate::train::init::seeded_init;

    fn model(grid_m: f32, patch_points: usize) -> Model {
        let config = TrainConfig {
            grid_m,
            patch_points,
            proxy: crate::bank::proxy::ProxyConfig {
                per_class: 4,
                ..Default::default()
            },
            ..TrainConfig::default()
        };
        let m = Model::new(config).unwrap();
        seeded_init(&m.varmap, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
        m
    }

    fn scene(n: usize) -> Vec<[f32; 3]> {
        (0..n)
            .map(|i| {
                let (x, y) = ((i % 60) as f32 * 0.05, (i / 60) as f32 * 0.05);
                [x, y, (x * 3.0).sin() * 0.2]
            })
            .collect()
    }

    #[test]
    fn every_point_is_predicted() {
        let pts = scene(3000);
        for (grid, n) in [(0.0, 256), (0.12, 200), (0.0, 10_000)] {
            let pred = predict(&model(grid, n), &pts, None).unwrap();
            assert_eq!(pred.len(), pts.len());
            assert!(pred.traversability.iter().all(|t| (0.0..=1.0).contains(t)));
            assert!(pred.margin.iter().all(|m| m.is_finite()));
            assert!(pred.proxy.iter().all(|&p| (0..8).contains(&p)));
            for i in 0..pts.len() {
                let expect = if pred.positive[i] {
                    pred.traversability[i]
                } else {
                    0.0
                };
                assert_eq!(pred.masked[i], expect);
                assert_eq!(pred.positive[i], pred.margin[i] > 0.0);
            }
            if grid > 0.0 {
                assert!(pred.subsampled < pts.len() / 3, "{}", pred.subsampled);
            }
            if n < pts.len() {
                assert!(
                    pred.patches > pts.len().min(pred.subsampled) / n,
                    "{}",
                    pred.patches
                );
            } else {
                assert_eq!(pred.patches, 1);
            }
        }
    }

    #[test]
    fn a_reloaded_model_predicts_identically() {
        let pts = scene(2000);
        let m = model(0.0, 500);
        let dir = tempfile::tempdir().unwrap();
        m.save(dir.path()).unwrap();
        let back = Model::load(dir.path()).unwrap();
        assert_eq!(
            predict(&m, &pts, None).unwrap(),
            predict(&back, &pts, None).unwrap()
        );
        assert!(predict(&m, &[], None).unwrap().is_empty());
    }

    #[test]
    fn watched_prediction_keeps_embeddings_and_cancels() {
        let pts = scene(3000);
        let m = model(0.0, 256);
        let plain = predict(&m, &pts, None).unwrap();
        let mut calls = Vec::new();
        let mut record = |done: usize, total: usize| {
            calls.push((done, total));
            true
        };
        let watch = Watch {
            embeddings: true,
            progress: &mut record,
        };
        let kept = predict_with(&m, &pts, None, watch).unwrap().unwrap();
        assert_eq!(kept.positive, plain.positive);
        assert_eq!(kept.proxy, plain.proxy);
        assert_eq!(kept.embedding_dim, 32);
        assert_eq!(kept.embedding.len(), pts.len() * 32);
        for i in [0, 1500, 2999] {
            let norm: f32 = kept
                .embedding_of(i)
                .iter()
                .map(|&v| (v as f32 / 127.0).powi(2))
                .sum();
            assert!((norm - 1.0).abs() < 0.05, "{norm}");
        }
        let last = *calls.last().unwrap();
        assert_eq!(last, (plain.patches, plain.patches));
        assert!(calls.windows(2).all(|w| w[0].0 < w[1].0));
        let mut stop = |_: usize, _: usize| false;
        let watch = Watch {
            embeddings: false,
            progress: &mut stop,
        };
        assert!(predict_with(&m, &pts, None, watch).unwrap().is_none());
    }
}
