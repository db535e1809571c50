//! Proxy-bank health, from the unit proxies alone (and, where points were
//! seen, their membership): how many proxies of each class are distinct
//! and occupied, and how close the two classes come.
//!
//! A healthy bank has no proxy of one class within cosine 0.9 of a proxy
//! of the other (DESIGN decision 6).
//!
//! ```
//! use travlab_core::bank::health::bank_health;
//! // K = 2 in 2-d: positives along x and y, negatives along -x and x.
//! let unit = [1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 1.0, 0.0];
//! let h = bank_health(&unit, 2, 2, Some(&[5, 0, 1, 1]));
//! assert_eq!((h.positive.distinct, h.negative.distinct), (2, 2));
//! assert_eq!((h.positive.occupied, h.negative.occupied), (Some(1), Some(2)));
//! assert_eq!(h.closest_cross_cosine, 1.0);
//! assert_eq!(h.cross_pairs_above_0_9, 1);
//! ```

use serde::{Deserialize, Serialize};

/// Two proxies closer than this cosine count as one spot.
pub const NEAR_COSINE: f64 = 0.9;

/// One class's proxies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClassHealth {
    pub proxies: usize,
    /// Proxies with no other proxy of the class within cosine 0.9.
    pub distinct: usize,
    /// Proxies that are the most similar proxy of at least one point (when
    /// points were seen).
    pub occupied: Option<usize>,
}

/// The bank's health.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BankHealth {
    pub positive: ClassHealth,
    pub negative: ClassHealth,
    /// The largest cosine between a positive and a negative proxy.
    pub closest_cross_cosine: f64,
    /// Positive/negative pairs with cosine above 0.9.
    pub cross_pairs_above_0_9: usize,
}

/// Health of `2 * per_class` proxies of `dim` values each, row-major,
/// positive rows first (normalised here, in f64); `members`, when given,
/// counts the points that took each proxy as their most similar.
pub fn bank_health(
    proxies: &[f32],
    per_class: usize,
    dim: usize,
    members: Option<&[u64]>,
) -> BankHealth {
    let unit: Vec<Vec<f64>> = proxies
        .chunks_exact(dim.max(1))
        .take(2 * per_class)
        .map(|row| {
            let norm = row.iter().map(|&x| (x as f64).powi(2)).sum::<f64>().sqrt();
            let norm = if norm > 0.0 { norm } else { 1.0 };
            row.iter().map(|&x| x as f64 / norm).collect()
        })
        .collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let (pos, neg) = unit.split_at(per_class.min(unit.len()));
    let class = |rows: &[Vec<f64>], first: usize| ClassHealth {
        proxies: rows.len(),
        distinct: (0..rows.len())
            .filter(|&i| (0..rows.len()).all(|j| j == i || dot(&rows[i], &rows[j]) < NEAR_COSINE))
            .count(),
        occupied: members.map(|m| {
            m.iter()
                .skip(first)
                .take(rows.len())
                .filter(|&&c| c > 0)
                .count()
        }),
    };
    let mut closest = f64::NEG_INFINITY;
    let mut above = 0;
    for a in pos {
        for b in neg {
            let c = dot(a, b);
            closest = closest.max(c);
            above += usize::from(c > NEAR_COSINE);
        }
    }
    BankHealth {
        positive: class(pos, 0),
        negative: class(neg, per_class),
        closest_cross_cosine: closest,
        cross_pairs_above_0_9: above,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit vector at `deg` degrees in the plane.
    fn at(deg: f64) -> [f32; 2] {
        let r = deg.to_radians();
        [r.cos() as f32, r.sin() as f32]
    }

    #[test]
    fn near_twins_are_not_distinct_and_cross_pairs_count() {
        // Positives at 0, 10 and 90 degrees (cos 10 deg = 0.985: twins);
        // negatives at 180, 95 and 270 degrees (95 deg lies 5 deg from a positive).
        let rows: Vec<f32> = [0.0, 10.0, 90.0, 180.0, 95.0, 270.0]
            .iter()
            .flat_map(|&d| at(d))
            .collect();
        let h = bank_health(&rows, 3, 2, None);
        assert_eq!(h.positive.proxies, 3);
        assert_eq!(h.positive.distinct, 1, "0 and 10 degrees are one spot");
        assert_eq!(h.negative.distinct, 3);
        assert_eq!(h.positive.occupied, None);
        assert!((h.closest_cross_cosine - 5f64.to_radians().cos()).abs() < 1e-6);
        assert_eq!(h.cross_pairs_above_0_9, 1);
    }

    #[test]
    fn scale_does_not_matter_and_members_count_per_class() {
        let rows = [3.0, 0.0, 0.0, 0.5, 0.0, -2.0, -7.0, 0.0];
        let h = bank_health(&rows, 2, 2, Some(&[0, 4, 0, 0]));
        assert_eq!((h.positive.distinct, h.negative.distinct), (2, 2));
        assert_eq!(h.positive.occupied, Some(1));
        assert_eq!(h.negative.occupied, Some(0));
        assert!((h.closest_cross_cosine - 0.0).abs() < 1e-12);
        assert_eq!(h.cross_pairs_above_0_9, 0);
    }
}
