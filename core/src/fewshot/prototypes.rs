//! Prototypes from support embeddings: a class's mean (ProtoNet), or the
//! means of the clusters around farthest-point seeds (MPTI).

/// Squared Euclidean distance of two rows.
pub(crate) fn dist2(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Scales a row to unit length (a zero row stays zero).
pub(crate) fn normalise(row: &mut [f32]) {
    let norm = row.iter().map(|v| v * v).sum::<f32>().sqrt();
    if norm > 1e-12 {
        row.iter_mut().for_each(|v| *v /= norm);
    }
}

/// The normalised mean of `rows` (`dim` values each); `None` without rows.
pub fn class_mean(rows: &[f32], dim: usize) -> Option<Vec<f32>> {
    let n = rows.len() / dim.max(1);
    if n == 0 {
        return None;
    }
    let mut mean = vec![0.0f32; dim];
    for row in rows.chunks_exact(dim) {
        mean.iter_mut().zip(row).for_each(|(m, v)| *m += v);
    }
    normalise(&mut mean);
    Some(mean)
}

/// `k` rows picked by farthest-point sampling, from row 0: each next seed is
/// the row farthest from every seed so far (ties to the lower index). Fewer
/// than `k` when there are fewer distinct rows.
pub fn farthest_point_seeds(rows: &[f32], dim: usize, k: usize) -> Vec<usize> {
    let n = rows.len() / dim.max(1);
    if n == 0 || k == 0 {
        return Vec::new();
    }
    let row = |i: usize| &rows[i * dim..(i + 1) * dim];
    let mut seeds = vec![0];
    let mut nearest: Vec<f32> = (0..n).map(|i| dist2(row(i), row(0))).collect();
    while seeds.len() < k.min(n) {
        let (far, &d) = nearest
            .iter()
            .enumerate()
            .fold((0, &f32::NEG_INFINITY), |best, cur| {
                if cur.1 > best.1 { cur } else { best }
            });
        if d <= 0.0 {
            break; // every row sits on a seed already
        }
        seeds.push(far);
        for (i, m) in nearest.iter_mut().enumerate() {
            *m = m.min(dist2(row(i), row(far)));
        }
    }
    seeds
}

/// The index (into `seeds`) of each row's nearest seed.
pub fn nearest_seed(rows: &[f32], dim: usize, seeds: &[usize]) -> Vec<usize> {
    rows.chunks_exact(dim)
        .map(|r| {
            let mut best = (0, f32::INFINITY);
            for (s, &i) in seeds.iter().enumerate() {
                let d = dist2(r, &rows[i * dim..(i + 1) * dim]);
                if d < best.1 {
                    best = (s, d);
                }
            }
            best.0
        })
        .collect()
}

/// MPTI's prototypes of one class: `k` farthest-point seeds, each row taken
/// by its nearest seed, each prototype its cluster's normalised mean.
/// Returns the prototypes (`dim` values each) and each row's cluster.
pub fn cluster_prototypes(rows: &[f32], dim: usize, k: usize) -> (Vec<f32>, Vec<usize>) {
    let seeds = farthest_point_seeds(rows, dim, k);
    let cluster = nearest_seed(rows, dim, &seeds);
    let mut protos = vec![0.0f32; seeds.len() * dim];
    for (row, &c) in rows.chunks_exact(dim).zip(&cluster) {
        protos[c * dim..(c + 1) * dim]
            .iter_mut()
            .zip(row)
            .for_each(|(p, v)| *p += v);
    }
    protos.chunks_exact_mut(dim).for_each(normalise);
    (protos, cluster)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_class_mean_is_the_normalised_average() {
        let rows = [1.0, 0.0, 0.0, 1.0];
        let m = class_mean(&rows, 2).unwrap();
        let h = std::f32::consts::FRAC_1_SQRT_2;
        assert!((m[0] - h).abs() < 1e-6 && (m[1] - h).abs() < 1e-6);
        assert_eq!(class_mean(&[], 2), None);
    }

    #[test]
    fn farthest_point_sampling_picks_the_far_corners_first() {
        let rows = [0.0, 0.0, 0.1, 0.0, 5.0, 0.0, 0.0, 3.0];
        // From row 0: distances 0.01, 25, 9 -> row 2; then min distances to
        // {0, 2}: row 1 0.01, row 3 min(9, 34) = 9 -> row 3.
        assert_eq!(farthest_point_seeds(&rows, 2, 3), vec![0, 2, 3]);
        assert_eq!(farthest_point_seeds(&rows, 2, 9), vec![0, 2, 3, 1]);
        // Duplicates stop the sampling short.
        assert_eq!(farthest_point_seeds(&[1.0, 1.0, 1.0, 1.0], 2, 2), vec![0]);
    }

    #[test]
    fn clusters_average_their_members() {
        // Two tight groups on the unit circle at 0 and 90 degrees.
        let rows = [1.0, 0.0, 0.99, 0.1, 0.0, 1.0, 0.1, 0.99];
        let (protos, cluster) = cluster_prototypes(&rows, 2, 2);
        assert_eq!(cluster, vec![0, 0, 1, 1]);
        let expect = {
            let mut a = vec![1.99, 0.1];
            normalise(&mut a);
            a
        };
        assert!((protos[0] - expect[0]).abs() < 1e-6 && (protos[1] - expect[1]).abs() < 1e-6);
        assert!((protos[2] - expect[1]).abs() < 1e-6 && (protos[3] - expect[0]).abs() < 1e-6);
    }
}
