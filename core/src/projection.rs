//! A 3-D view of high-dimensional rows: their projection on the three
//! principal axes (PCA), so a researcher can see the proxy bank.

/// Rows of `dim` values (row-major) projected on their three principal
/// axes, centred on their mean; the axes are ordered by variance and each
/// points so that its largest loading is positive (a bank projects the same
/// way each time). Fewer than three dimensions pad with zeros.
pub fn pca_3d(rows: &[f32], dim: usize) -> Vec<[f32; 3]> {
    if dim == 0 {
        return Vec::new();
    }
    let n = rows.len() / dim;
    if n == 0 {
        return Vec::new();
    }
    let mut mean = vec![0.0f64; dim];
    for row in rows.chunks_exact(dim) {
        for (m, &x) in mean.iter_mut().zip(row) {
            *m += x as f64 / n as f64;
        }
    }
    let centred: Vec<Vec<f64>> = rows
        .chunks_exact(dim)
        .map(|row| row.iter().zip(&mean).map(|(&x, m)| x as f64 - m).collect())
        .collect();
    let mut cov = vec![vec![0.0f64; dim]; dim];
    for r in &centred {
        for i in 0..dim {
            for j in 0..dim {
                cov[i][j] += r[i] * r[j];
            }
        }
    }
    let axes = top_eigenvectors(cov, 3.min(dim));
    centred
        .iter()
        .map(|r| {
            let mut p = [0.0f32; 3];
            for (k, axis) in axes.iter().enumerate() {
                p[k] = r.iter().zip(axis).map(|(a, b)| a * b).sum::<f64>() as f32;
            }
            p
        })
        .collect()
}

/// The `count` leading eigenvectors of a symmetric matrix, by power
/// iteration with deflation (the bank is 2K x 32: small and exact enough).
fn top_eigenvectors(mut m: Vec<Vec<f64>>, count: usize) -> Vec<Vec<f64>> {
    let dim = m.len();
    let mut axes = Vec::new();
    for k in 0..count {
        // A start that no axis is orthogonal to in general, the same each run.
        let mut v: Vec<f64> = (0..dim).map(|i| 1.0 + ((i + k) % 7) as f64 * 0.1).collect();
        let mut value = 0.0;
        for _ in 0..500 {
            let w: Vec<f64> = m
                .iter()
                .map(|row| row.iter().zip(&v).map(|(a, b)| a * b).sum())
                .collect();
            let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm < 1e-30 {
                break;
            }
            let next: Vec<f64> = w.iter().map(|x| x / norm).collect();
            let change: f64 = next.iter().zip(&v).map(|(a, b)| (a - b).abs()).sum();
            v = next;
            value = norm;
            if change < 1e-12 {
                break;
            }
        }
        let largest = v
            .iter()
            .copied()
            .max_by(|a, b| a.abs().total_cmp(&b.abs()))
            .unwrap_or(1.0);
        if largest < 0.0 {
            v.iter_mut().for_each(|x| *x = -*x);
        }
        for i in 0..dim {
            for j in 0..dim {
                m[i][j] -= value * v[i] * v[j];
            }
        }
        axes.push(v);
    }
    axes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_on_known_axes_project_by_variance() {
        // In 4-d: spread 3 along e2, 2 along e0, 1 along e3, none along e1.
        let mut rows = Vec::new();
        for s in [-1.0f32, 1.0] {
            rows.extend([0.0, 0.0, 3.0 * s, 0.0]);
            rows.extend([2.0 * s, 0.0, 0.0, 0.0]);
            rows.extend([0.0, 0.0, 0.0, s]);
        }
        let p = pca_3d(&rows, 4);
        assert_eq!(p.len(), 6);
        let close = |a: [f32; 3], b: [f32; 3]| a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-5);
        // The first axis is e2, the second e0, the third e3 (largest loading positive).
        assert!(close(p[0], [-3.0, 0.0, 0.0]), "{:?}", p[0]);
        assert!(close(p[1], [0.0, -2.0, 0.0]), "{:?}", p[1]);
        assert!(close(p[2], [0.0, 0.0, -1.0]), "{:?}", p[2]);
        assert!(close(p[3], [3.0, 0.0, 0.0]), "{:?}", p[3]);
    }

    #[test]
    fn projection_keeps_distances_of_a_three_dimensional_cloud() {
        // Rows that span only 3 of 8 dimensions: PCA loses nothing.
        let basis = [
            [0.5f32, 0.5, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5],
            [0.5, -0.5, 0.5, -0.5, 0.0, 0.0, 0.0, 0.0],
        ];
        let coords = [
            [1.0f32, 2.0, 0.5],
            [-1.0, 0.3, 2.0],
            [0.2, -2.0, -1.0],
            [3.0, 1.0, 0.0],
        ];
        let rows: Vec<f32> = coords
            .iter()
            .flat_map(|c| (0..8).map(move |d| (0..3).map(|k| c[k] * basis[k][d]).sum::<f32>()))
            .collect();
        let p = pca_3d(&rows, 8);
        let dist = |a: &[f32], b: &[f32]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f32>()
                .sqrt()
        };
        for i in 0..4 {
            for j in 0..4 {
                let want = dist(&coords[i], &coords[j]);
                assert!((dist(&p[i], &p[j]) - want).abs() < 1e-4, "{i} {j}");
            }
        }
        assert!(pca_3d(&[], 8).is_empty());
        assert_eq!(pca_3d(&[1.0, 2.0], 2), vec![[0.0, 0.0, 0.0]]);
    }
}
