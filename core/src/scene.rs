//! The scene: one point cloud as a struct of arrays.

use serde::{Deserialize, Serialize};

/// The part a scene plays in training and evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    Query,
    Support,
    Eval,
}

impl Role {
    pub const ALL: [Role; 3] = [Role::Query, Role::Support, Role::Eval];

    pub fn name(self) -> &'static str {
        match self {
            Role::Query => "query",
            Role::Support => "support",
            Role::Eval => "eval",
        }
    }
}

/// A per-point vector of a scene whose length is not the scene's.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{name} has {len} entries for {points} points")]
pub struct LengthMismatch {
    pub name: &'static str,
    pub len: usize,
    pub points: usize,
}

/// Per-point class of a scene, as stored in the PLY `label` property.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum Label {
    /// Not labelled (query: not driven over; support: not evident). Ignored by losses.
    #[default]
    Unlabeled = 0,
    /// Traversable, `y = 1`.
    Positive = 1,
    /// Non-traversable, `y = 0`.
    Negative = 2,
}

impl Label {
    /// All labels in the order of their stored value.
    pub const ALL: [Label; 3] = [Label::Unlabeled, Label::Positive, Label::Negative];

    /// The label stored as `value`, or `None` for values outside 0..=2.
    pub fn from_u8(value: u8) -> Option<Label> {
        match value {
            0 => Some(Label::Unlabeled),
            1 => Some(Label::Positive),
            2 => Some(Label::Negative),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Label::Unlabeled => "unlabeled",
            Label::Positive => "positive",
            Label::Negative => "negative",
        }
    }
}

/// One point cloud.
///
/// Positions are `f32` relative to a `f64` origin, so georeferenced clouds
/// (UTM coordinates in the millions of metres) keep centimetre precision.
/// Every per-point vector has `len()` entries.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Scene {
    /// World position of the scene's local frame, in metres.
    pub origin_m: [f64; 3],
    /// Point positions relative to `origin_m`, in metres.
    pub positions_m: Vec<[f32; 3]>,
    /// LiDAR intensity / remission, where the source has it.
    pub intensity: Option<Vec<f32>>,
    /// Per-point label; all `Unlabeled` when the source has none.
    pub labels: Vec<Label>,
    /// Traversability `a` in [0, 1] (1 = easiest), NaN where unknown.
    pub traversability: Option<Vec<f32>>,
    /// Dataset class id (SemanticKITTI semantic id, or synth's class).
    pub class_ids: Option<Vec<u16>>,
}

/// Axis-aligned bounds of `positions`, `None` when empty.
pub fn bounds(positions: &[[f32; 3]]) -> Option<([f32; 3], [f32; 3])> {
    let first = *positions.first()?;
    let (mut lo, mut hi) = (first, first);
    for p in positions {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    Some((lo, hi))
}

/// Equal when every value is; NaN traversability (unknown) equals NaN.
impl PartialEq for Scene {
    fn eq(&self, other: &Scene) -> bool {
        fn same_floats(a: &Option<Vec<f32>>, b: &Option<Vec<f32>>) -> bool {
            match (a, b) {
                (Some(a), Some(b)) => {
                    a.len() == b.len()
                        && a.iter()
                            .zip(b)
                            .all(|(x, y)| x == y || (x.is_nan() && y.is_nan()))
                }
                (None, None) => true,
                _ => false,
            }
        }
        self.origin_m == other.origin_m
            && self.positions_m == other.positions_m
            && self.labels == other.labels
            && self.class_ids == other.class_ids
            && same_floats(&self.intensity, &other.intensity)
            && same_floats(&self.traversability, &other.traversability)
    }
}

impl Scene {
    /// A scene of unlabeled points at the given positions.
    pub fn from_positions(positions_m: Vec<[f32; 3]>) -> Scene {
        let n = positions_m.len();
        Scene {
            positions_m,
            labels: vec![Label::Unlabeled; n],
            ..Scene::default()
        }
    }

    pub fn len(&self) -> usize {
        self.positions_m.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions_m.is_empty()
    }

    /// Axis-aligned bounds of the local positions, `None` when empty.
    pub fn bounds_m(&self) -> Option<([f32; 3], [f32; 3])> {
        bounds(&self.positions_m)
    }

    /// Number of points per label, indexed by the label's stored value.
    pub fn label_counts(&self) -> [usize; 3] {
        let mut counts = [0; 3];
        for &l in &self.labels {
            counts[l as usize] += 1;
        }
        counts
    }

    /// Checks that every per-point vector has one entry per point.
    pub fn check_lengths(&self) -> Result<(), LengthMismatch> {
        let points = self.len();
        let check = |name: &'static str, len: Option<usize>| match len {
            Some(len) if len != points => Err(LengthMismatch { name, len, points }),
            _ => Ok(()),
        };
        check("labels", Some(self.labels.len()))?;
        check("intensity", self.intensity.as_ref().map(Vec::len))?;
        check("traversability", self.traversability.as_ref().map(Vec::len))?;
        check("class_ids", self.class_ids.as_ref().map(Vec::len))
    }

    /// Keeps the points at `indices`, in that order.
    pub fn select(&self, indices: &[usize]) -> Scene {
        fn pick<T: Copy>(v: &[T], idx: &[usize]) -> Vec<T> {
            idx.iter().map(|&i| v[i]).collect()
        }
        Scene {
            origin_m: self.origin_m,
            positions_m: pick(&self.positions_m, indices),
            intensity: self.intensity.as_deref().map(|v| pick(v, indices)),
            labels: pick(&self.labels, indices),
            traversability: self.traversability.as_deref().map(|v| pick(v, indices)),
            class_ids: self.class_ids.as_deref().map(|v| pick(v, indices)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn label_values_round_trip() {
        for l in Label::ALL {
            assert_eq!(Label::from_u8(l as u8), Some(l));
        }
        assert_eq!(Label::from_u8(3), None);
    }

    #[test]
    fn bounds_counts_and_select() {
        let mut s = Scene::from_positions(vec![[0.0, 1.0, 2.0], [-1.0, 5.0, 0.5], [3.0, 0.0, 1.0]]);
        s.labels[1] = Label::Positive;
        s.labels[2] = Label::Negative;
        assert_eq!(s.bounds_m(), Some(([-1.0, 0.0, 0.5], [3.0, 5.0, 2.0])));
        assert_eq!(s.label_counts(), [1, 1, 1]);
        let t = s.select(&[2, 1]);
        assert_eq!(t.positions_m, vec![[3.0, 0.0, 1.0], [-1.0, 5.0, 0.5]]);
        assert_eq!(t.labels, vec![Label::Negative, Label::Positive]);
        assert!(t.check_lengths().is_ok());
        assert_eq!(Scene::default().bounds_m(), None);
    }
}
