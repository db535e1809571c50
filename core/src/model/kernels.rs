//! Kernel helpers shared by the fused inference network and the training
//! ops: multiply-add with or without FMA, the AVX2 + FMA dispatch, a
//! vectorisable `exp`, and prefetching.

/// Multiply-add: fused where the CPU has FMA, plain elsewhere.
pub(crate) trait Arith {
    fn fma(a: f32, b: f32, c: f32) -> f32;
}

#[cfg(target_arch = "x86_64")]
pub(crate) struct Fused;
pub(crate) struct Plain;

#[cfg(target_arch = "x86_64")]
impl Arith for Fused {
    #[inline(always)]
    fn fma(a: f32, b: f32, c: f32) -> f32 {
        a.mul_add(b, c)
    }
}

impl Arith for Plain {
    #[inline(always)]
    fn fma(a: f32, b: f32, c: f32) -> f32 {
        a * b + c
    }
}

/// `out[..n] += sum_o x[o] * m[o * n ..][..n]`: a row vector times a
/// row-major matrix, `n` outputs kept in registers.
#[inline(always)]
pub(crate) fn vec_mat<A: Arith>(x: &[f32], m: &[f32], out: &mut [f32]) {
    match out.len() {
        8 => vec_mat_n::<A, 8>(x, m, out),
        16 => vec_mat_n::<A, 16>(x, m, out),
        32 => vec_mat_n::<A, 32>(x, m, out),
        64 => vec_mat_n::<A, 64>(x, m, out),
        128 => vec_mat_n::<A, 128>(x, m, out),
        256 => vec_mat_n::<A, 256>(x, m, out),
        n => {
            for (&xi, row) in x.iter().zip(m.chunks_exact(n)) {
                for (o, &w) in out.iter_mut().zip(row) {
                    *o = A::fma(xi, w, *o);
                }
            }
        }
    }
}

/// `acc += sum_o x[o] * m[o * N ..][..N]`, the sums kept in registers.
#[inline(always)]
pub(crate) fn mat_acc<A: Arith, const N: usize>(x: &[f32], m: &[f32], acc: &mut [f32; N]) {
    let (rows, _) = m.as_chunks::<N>();
    for (&xi, row) in x.iter().zip(rows) {
        for o in 0..N {
            acc[o] = A::fma(xi, row[o], acc[o]);
        }
    }
}

#[inline(always)]
pub(crate) fn vec_mat_n<A: Arith, const N: usize>(x: &[f32], m: &[f32], out: &mut [f32]) {
    let mut acc = [0.0f32; N];
    acc.copy_from_slice(&out[..N]);
    mat_acc::<A, N>(x, m, &mut acc);
    out[..N].copy_from_slice(&acc);
}

/// `v * slope` where `sign < 0`, else `v`: the leaky ReLU (`sign = v`)
/// and its gradient (`sign` the output, which has the input's sign; `v`
/// the output's gradient) alike.
#[inline(always)]
pub(crate) fn leaky(slope: Option<f32>, sign: f32, v: f32) -> f32 {
    match slope {
        Some(a) if sign < 0.0 => v * a,
        _ => v,
    }
}

/// [`leaky`] in place; nothing without a slope.
#[inline(always)]
pub(crate) fn leaky_in_place(slope: Option<f32>, v: &mut [f32]) {
    // The slope out of the loop, so that it vectorises.
    if let Some(a) = slope {
        for x in v.iter_mut() {
            *x = if *x < 0.0 { *x * a } else { *x };
        }
    }
}

/// `exp(x)` for `x <= 0` (softmax after subtracting the max), in plain
/// arithmetic the compiler vectorises: `2^k * e^r` with `|r| <= ln2 / 2`
/// and a degree-6 Taylor polynomial (relative error under 5e-7).
#[inline(always)]
pub(crate) fn exp_nonpositive(x: f32) -> f32 {
    // ln 2 in two parts (Cody and Waite): k * LN2_HI is exact.
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    let x = x.max(-87.0);
    // Round to nearest by the 1.5 * 2^23 trick (no SSE4.1 needed).
    let k = (x * std::f32::consts::LOG2_E + 12_582_912.0) - 12_582_912.0;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let p = 1.0
        + r * (1.0
            + r * (0.5
                + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r * (1.0 / 720.0))))));
    // 2^k from the bits of k + 127 + 2^23, whose mantissa holds k + 127:
    // adds and a shift, no float-to-int conversion.
    p * f32::from_bits((k + (127.0 + 8_388_608.0)).to_bits() << 23)
}

/// Asks the cache for every line of `row` ahead of its use: neighbour
/// lists send each pair to a random row of a table larger than L2, and a
/// point's pairs are read a point after they are asked for.
#[inline(always)]
pub(crate) fn prefetch(row: &[f32]) {
    #[cfg(target_arch = "x86_64")]
    for line in row.chunks(16) {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: a prefetch reads nothing the program sees and cannot
        // fault; SSE is in every x86-64 CPU.
        #[allow(unsafe_code)]
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(line.as_ptr().cast())
        };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = row;
}

/// Proof that this CPU runs AVX2 + FMA code: only [`Fma::detect`] makes
/// one, so a kernel's AVX2 version runs only where it may.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Fma(());

impl Fma {
    /// `Some` where the CPU has AVX2 and FMA.
    pub(crate) fn detect() -> Option<Fma> {
        #[cfg(target_arch = "x86_64")]
        {
            static FMA: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
            let has = *FMA.get_or_init(|| {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            });
            has.then_some(Fma(()))
        }
        #[cfg(not(target_arch = "x86_64"))]
        None
    }
}

/// Runs kernel `$generic` compiled for AVX2 + FMA where the CPU has them
/// (`fma` is `Some`). `$generic` must be `#[inline(always)]`: only inlined
/// into the AVX2 function is it compiled for AVX2; called from it, its
/// `mul_add` is a software `fmaf` (six times slower for the whole training
/// step).
macro_rules! with_fma {
    ($generic:ident, $avx:ident, ($($arg:ident: $ty:ty),*)) => {
        $crate::model::kernels::with_fma!($generic, $avx, <>, ($($arg: $ty),*));
    };
    // With type parameters after the arithmetic's, as `<W: Widths>`.
    ($generic:ident, $avx:ident, <$($p:ident: $bound:path),*>, ($($arg:ident: $ty:ty),*)) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        #[allow(clippy::too_many_arguments)]
        fn $avx<$($p: $bound),*>($($arg: $ty),*) {
            $generic::<Fused, $($p),*>($($arg),*)
        }

        #[allow(clippy::too_many_arguments)]
        pub(super) fn dispatch<$($p: $bound),*>(fma: Option<Fma>, $($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if fma.is_some() {
                // SAFETY: an `Fma` exists only where the CPU has AVX2 and
                // FMA (`Fma::detect`), the features `$avx` is compiled for.
                #[allow(unsafe_code)]
                unsafe { $avx($($arg),*) };
                return;
            }
            let _ = fma;
            $generic::<Plain, $($p),*>($($arg),*)
        }
    };
}

pub(crate) use with_fma;
