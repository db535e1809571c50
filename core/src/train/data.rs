//! Training data in memory, and the patches an episode samples from it.

use rand::Rng;

use crate::scene::{Label, Scene};
use crate::spacing::{ResampleBy, Resampling, subsample_for};
use crate::spatial::{SceneRows, Tree, grid_subsample, patch, patch_neighbours, tree};

/// One scene ready for sampling: positions, labels, traversability and a
/// k-d tree over them.
pub struct SceneData {
    pub positions: Vec<[f32; 3]>,
    pub labels: Vec<Label>,
    /// `a` per point, NaN where unknown (or none at all).
    pub traversability: Option<Vec<f32>>,
    pub intensity: Option<Vec<f32>>,
    pub tree: Tree,
    /// Each point's nearest others: a patch's neighbour lists come from
    /// them rather than from a search of its own.
    rows: SceneRows,
    /// Indices of labelled points (seeds for balanced support patches).
    labelled: Vec<u32>,
}

/// A patch: the `n` nearest points of a seed, centred on the seed.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    pub points: Vec<[f32; 3]>,
    pub labels: Vec<Label>,
    pub traversability: Vec<f32>,
    /// Intensity per point, when the scene has it.
    pub intensity: Option<Vec<f32>>,
    /// Indices into the scene.
    pub indices: Vec<u32>,
    /// The `K` nearest of each point within the patch, nearest first, as
    /// indices into `points`; `None` once augmentation has moved points
    /// relative to each other.
    pub neighbours: Option<Vec<u32>>,
}

impl Patch {
    pub fn count(&self, label: Label) -> usize {
        self.labels.iter().filter(|&&l| l == label).count()
    }
}

impl SceneData {
    pub fn new(scene: &Scene) -> SceneData {
        let labelled = (0..scene.len() as u32)
            .filter(|&i| scene.labels[i as usize] != Label::Unlabeled)
            .collect();
        let tree = tree(&scene.positions_m);
        SceneData {
            positions: scene.positions_m.clone(),
            labels: scene.labels.clone(),
            traversability: scene.traversability.clone(),
            intensity: scene.intensity.clone(),
            rows: SceneRows::new(&tree, &scene.positions_m),
            tree,
            labelled,
        }
    }

    /// `scene` grid sub-sampled at `cell_m` (0: every point), as training
    /// and inference both see it.
    pub fn subsampled(scene: &Scene, cell_m: f32) -> SceneData {
        SceneData::new(&grid_scene(scene, cell_m))
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Points with a label.
    pub fn labelled_count(&self) -> usize {
        self.labelled.len()
    }

    /// The `n` points nearest to point `seed`, with their neighbour lists.
    pub fn patch_at(&self, seed: usize, n: usize) -> Patch {
        let mut p = self.points_at(seed, n);
        self.add_neighbours(&mut p);
        p
    }

    /// The patch's neighbour lists, from the scene's rows.
    fn add_neighbours(&self, p: &mut Patch) {
        p.neighbours = Some(patch_neighbours(&self.rows, &p.indices, &p.points));
    }

    /// [`SceneData::patch_at`] without the lists (a candidate patch).
    fn points_at(&self, seed: usize, n: usize) -> Patch {
        let centre = self.positions[seed];
        let indices = patch(&self.tree, centre, n.min(self.len()));
        let points: Vec<[f32; 3]> = indices
            .iter()
            .map(|&i| {
                let p = self.positions[i as usize];
                [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]]
            })
            .collect();
        Patch {
            neighbours: None,
            points,
            labels: indices.iter().map(|&i| self.labels[i as usize]).collect(),
            traversability: indices
                .iter()
                .map(|&i| {
                    self.traversability
                        .as_ref()
                        .map_or(f32::NAN, |t| t[i as usize])
                })
                .collect(),
            intensity: self
                .intensity
                .as_ref()
                .map(|v| indices.iter().map(|&i| v[i as usize]).collect()),
            indices,
        }
    }

    /// A patch around a random point (query scenes).
    pub fn random_patch(&self, n: usize, rng: &mut impl Rng) -> Patch {
        self.patch_at(rng.random_range(0..self.len()), n)
    }

    /// A patch around a labelled point whose positive and negative counts
    /// are the most even of up to 16 tries, the first at least 1:3 (support
    /// scenes).
    pub fn balanced_patch(&self, n: usize, rng: &mut impl Rng) -> Patch {
        if self.labelled.is_empty() {
            return self.random_patch(n, rng);
        }
        let mut best: Option<(f32, Patch)> = None;
        for _ in 0..16 {
            let seed = self.labelled[rng.random_range(0..self.labelled.len())] as usize;
            let p = self.points_at(seed, n);
            let (pos, neg) = (
                p.count(Label::Positive) as f32,
                p.count(Label::Negative) as f32,
            );
            let balance = pos.min(neg) / (pos + neg).max(1.0);
            if best.as_ref().is_none_or(|(b, _)| balance > *b) {
                best = Some((balance, p));
            }
            if balance >= 0.25 {
                break;
            }
        }
        let mut best = best.expect("tried at least once").1;
        // Only the patch kept needs its lists.
        self.add_neighbours(&mut best);
        best
    }
}

/// The scenes of a training run.
pub struct TrainData {
    pub query: Vec<SceneData>,
    pub support: Vec<SceneData>,
}

/// `scene` grid sub-sampled at `cell_m` (0: as it is).
pub fn grid_scene(scene: &Scene, cell_m: f32) -> Scene {
    if cell_m > 0.0 {
        let kept: Vec<usize> = grid_subsample(&scene.positions_m, cell_m)
            .into_iter()
            .map(|i| i as usize)
            .collect();
        scene.select(&kept)
    } else {
        scene.clone()
    }
}

/// How the scenes of a training run were brought to one point spacing.
#[derive(Clone, Debug, PartialEq)]
pub struct SpacingReport {
    pub spacing_m: f32,
    /// Per scene (query first), how it was sub-sampled beyond the grid.
    pub scenes: Vec<Resampling>,
}

impl TrainData {
    /// Query and support scenes, each already grid sub-sampled
    /// ([`grid_scene`]), at one point spacing: `spacing_m`, or where that is
    /// 0 the sparsest scene's. A scene denser than that is brought to it
    /// `by` thinning or a coarser grid (a scene as sparse is kept as it is).
    pub fn at_one_spacing(
        query: Vec<Scene>,
        support: Vec<Scene>,
        spacing_m: f32,
        by: ResampleBy,
    ) -> (TrainData, SpacingReport) {
        let measured: Vec<f32> = query
            .iter()
            .chain(&support)
            .map(|s| crate::spacing::point_spacing_m(&s.positions_m))
            .collect();
        let target = if spacing_m > 0.0 {
            spacing_m
        } else {
            measured.iter().copied().fold(0.0, f32::max)
        };
        let mut scenes = Vec::new();
        let mut bring = |scene: Scene, own: f32| {
            let (r, kept) = if own >= crate::spacing::DENSER * target {
                (Resampling::at_grid(0.0, own), None)
            } else {
                subsample_for(&scene.positions_m, 0.0, target, by)
            };
            scenes.push(r);
            match kept {
                Some(k) => {
                    let k: Vec<usize> = k.into_iter().map(|i| i as usize).collect();
                    SceneData::new(&scene.select(&k))
                }
                None => SceneData::new(&scene),
            }
        };
        let nq = query.len();
        let query: Vec<SceneData> = query
            .into_iter()
            .zip(&measured)
            .map(|(s, &m)| bring(s, m))
            .collect();
        let support: Vec<SceneData> = support
            .into_iter()
            .zip(&measured[nq..])
            .map(|(s, &m)| bring(s, m))
            .collect();
        let report = SpacingReport {
            spacing_m: target,
            scenes,
        };
        (TrainData { query, support }, report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn patches_are_centred_and_balanced() {
        // Stripes four points wide, positive and negative in turn.
        let mut scene = Scene::from_positions(
            (0..400)
                .map(|i| [(i % 20) as f32, (i / 20) as f32, 0.0])
                .collect(),
        );
        for (i, l) in scene.labels.iter_mut().enumerate() {
            *l = if (i % 20) / 4 % 2 == 0 {
                Label::Positive
            } else {
                Label::Negative
            };
        }
        let data = SceneData::new(&scene);
        let p = data.patch_at(0, 9);
        assert_eq!(p.points[0], [0.0, 0.0, 0.0]);
        assert_eq!(p.indices.len(), 9);
        assert!(p.traversability.iter().all(|t| t.is_nan()));
        let b = data.balanced_patch(40, &mut ChaCha8Rng::seed_from_u64(1));
        let (pos, neg) = (b.count(Label::Positive), b.count(Label::Negative));
        assert!(pos >= 10 && neg >= 10, "balanced: {pos} / {neg}");
        // Both kinds carry their lists, within the patch.
        for q in [&p, &b] {
            let nb = q.neighbours.as_ref().expect("lists");
            assert_eq!(nb.len(), q.points.len() * crate::spatial::K);
            assert!(nb.iter().all(|&j| (j as usize) < q.points.len()));
        }
        assert_eq!(
            data.patch_at(5, 10_000).indices.len(),
            400,
            "a small scene gives all its points"
        );
    }
}
