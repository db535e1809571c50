//! A row-major matrix product through the gemm crate, called as candle's
//! CPU matmul calls it (so a product here rounds as candle's would), for
//! the kernels that keep their data out of tensors (the fused shared MLP
//! and EM), and as a tensor op whose threads a browser's worker can use.

use candle_core::{CpuStorage, CustomOp2, DType, Layout, Result, Shape, Tensor, bail};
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
    if k == 0 {
        return Ok(vec![0.0; m * n]);
    }
    // Not zeroed first: gemm without `read_dst` writes every element of
    // `dst` and reads none (a zeroed buffer was 1.6 % of a training step).
    let mut dst: Vec<f32> = Vec::with_capacity(m * n);
    // SAFETY: every element read lies inside `lhs` and `rhs` (checked
    // above); `dst`'s buffer holds the `m * n` values gemm writes, all of
    // them since `k > 0` and `read_dst` is false, before the length is set;
    // nothing else aliases them.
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
        dst.set_len(m * n);
    }
    Ok(dst)
}

/// `a (m, k) * b (k, n)` as candle's `matmul`, with its products, forward
/// and backward, on [`product`]'s threads: in a browser's worker candle's
/// own matmul runs on one thread. Elsewhere it rounds as candle's does.
pub fn matmul(a: &Tensor, b: &Tensor) -> Result<Tensor> {
    let f32_cpu = |t: &Tensor| t.dtype() == DType::F32 && t.device().is_cpu() && t.rank() == 2;
    if !(f32_cpu(a) && f32_cpu(b)) {
        return a.matmul(b);
    }
    a.apply_op2_arc(b, std::sync::Arc::new(Box::new(MatMul)))
}

/// [`matmul`]'s op: its backward pass is two more of it, as candle's is
/// two more matmuls.
struct MatMul;

/// A 2-D operand's values from its first element on, and its strides.
fn operand<'a>(s: &'a CpuStorage, l: &Layout) -> Result<(&'a [f32], (usize, usize))> {
    let CpuStorage::F32(v) = s else {
        bail!("matmul: expected f32");
    };
    let stride = l.stride();
    Ok((&v[l.start_offset()..], (stride[0], stride[1])))
}

impl CustomOp2 for MatMul {
    fn name(&self) -> &'static str {
        "matmul"
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        let ((m, k), (k2, n)) = (l1.shape().dims2()?, l2.shape().dims2()?);
        if k != k2 {
            bail!("matmul of ({m}, {k}) by ({k2}, {n})");
        }
        let (a, a_strides) = operand(s1, l1)?;
        let (b, b_strides) = operand(s2, l2)?;
        let out = product((m, n, k), a, a_strides, b, b_strides)?;
        Ok((CpuStorage::F32(out), Shape::from((m, n))))
    }

    fn bwd(
        &self,
        a: &Tensor,
        b: &Tensor,
        _res: &Tensor,
        grad: &Tensor,
    ) -> Result<(Option<Tensor>, Option<Tensor>)> {
        Ok((Some(matmul(grad, &b.t()?)?), Some(matmul(&a.t()?, grad)?)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{Device, Var};

    fn bits(t: &Tensor) -> Vec<u32> {
        let v: Vec<f32> = t.flatten_all().unwrap().to_vec1().unwrap();
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// Values and both gradients bit for bit as candle's matmul, with a
    /// transposed operand as the bank's product has.
    #[test]
    fn matmul_is_candles() {
        let dev = Device::Cpu;
        let a = Var::randn(0f32, 1.0, (300, 40), &dev).unwrap();
        let p = Var::randn(0f32, 1.0, (70, 40), &dev).unwrap();
        let w = Tensor::randn(0f32, 1.0, (300, 70), &dev).unwrap();
        let ours = matmul(a.as_tensor(), &p.t().unwrap()).unwrap();
        let theirs = a.matmul(&p.t().unwrap()).unwrap();
        assert_eq!(bits(&ours), bits(&theirs));
        let g_ours = (ours * &w).unwrap().sum_all().unwrap().backward().unwrap();
        let g_theirs = (theirs * &w)
            .unwrap()
            .sum_all()
            .unwrap()
            .backward()
            .unwrap();
        for v in [&a, &p] {
            let (x, y) = (g_ours.get(v).unwrap(), g_theirs.get(v).unwrap());
            assert_eq!(x.dims(), y.dims());
            assert_eq!(bits(x), bits(y));
        }
    }

    /// Against sums written out, on a narrowed (offset) operand.
    #[test]
    fn matmul_by_hand() {
        let dev = Device::Cpu;
        let a = Tensor::new(&[[9f32, 9.0], [1.0, 2.0], [3.0, 4.0]], &dev).unwrap();
        let b = Tensor::new(&[[1f32, 0.0, -1.0], [2.0, 1.0, 0.5]], &dev).unwrap();
        let c = matmul(&a.narrow(0, 1, 2).unwrap(), &b).unwrap();
        let want = [[5f32, 2.0, 0.0], [11.0, 4.0, -1.0]];
        assert_eq!(c.to_vec2::<f32>().unwrap(), want);
        assert!(matmul(&b, &b).is_err());
    }
}
