//! A row-major matrix product through the gemm crate, called as candle's
//! CPU matmul calls it (so a product here rounds as candle's would), for
//! the kernels that keep their data out of tensors: the fused shared MLP
//! and EM.

use candle_core::{Result, bail};
use gemm::{Parallelism, gemm};

/// `lhs (m, k) * rhs (k, n)`, row-major `(m, n)`, each operand read
/// through its `(row, column)` element strides, as candle's CPU matmul
/// calls gemm, on candle's threads.
pub(crate) fn product(
    dims: (usize, usize, usize),
    lhs: &[f32],
    lhs_strides: (usize, usize),
    rhs: &[f32],
    rhs_strides: (usize, usize),
) -> Result<Vec<f32>> {
    // A browser's worker has no core count candle can read (it says 1);
    // its rayon pool has the page's cores.
    #[cfg(not(target_arch = "wasm32"))]
    let threads = candle_core::utils::get_num_threads();
    #[cfg(target_arch = "wasm32")]
    let threads = rayon::current_num_threads();
    let parallelism = if threads > 1 {
        Parallelism::Rayon(threads)
    } else {
        Parallelism::None
    };
    product_with(dims, lhs, lhs_strides, rhs, rhs_strides, parallelism)
}

/// [`product`] on the threads `parallelism` says (`Parallelism::None`: the
/// calling thread, for kernels that already run one task per patch or per
/// block of rows).
pub(crate) fn product_with(
    (m, n, k): (usize, usize, usize),
    lhs: &[f32],
    (lhs_rs, lhs_cs): (usize, usize),
    rhs: &[f32],
    (rhs_rs, rhs_cs): (usize, usize),
    parallelism: Parallelism,
) -> Result<Vec<f32>> {
    let last = |rs: usize, cs: usize, rows: usize, cols: usize| {
        (rows.max(1) - 1) * rs + (cols.max(1) - 1) * cs
    };
    if m * k > 0 && last(lhs_rs, lhs_cs, m, k) >= lhs.len()
        || k * n > 0 && last(rhs_rs, rhs_cs, k, n) >= rhs.len()
    {
        bail!("product of ({m}, {k}) by ({k}, {n}): an operand is too short");
    }
    let mut dst = vec![0.0f32; m * n];
    // SAFETY: every element read lies inside `lhs` and `rhs` (checked
    // above) and `dst` holds the `m * n` written; nothing else aliases them.
    #[allow(unsafe_code)]
    unsafe {
        gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            false,
            lhs.as_ptr(),
            lhs_cs as isize,
            lhs_rs as isize,
            rhs.as_ptr(),
            rhs_cs as isize,
            rhs_rs as isize,
            0.0,
            1.0,
            false,
            false,
            false,
            parallelism,
        );
    }
    Ok(dst)
}
