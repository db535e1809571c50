//! Attentive pooling's training op, forward and backward, at the default
//! backbone's two widths and a training step's sizes (two patches of
//! 45,056 points: 90,112 points in the first block, 22,528 in the
//! second), over random neighbours (a pyramid's points are shuffled, so
//! its neighbour lists are as scattered).

use std::sync::Arc;

use candle_core::{Device, Tensor, Var};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use travlab_core::model::attentive_pool;
use travlab_core::spatial::K;

// As the `travlab` binary allocates: glibc would return each of the op's
// buffers to the OS and fault it in again, a third of the time.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// mimalloc's `mi_option_purge_delay` (v3), as `app/src/main.rs` sets it.
const MI_OPTION_PURGE_DELAY: libmimalloc_sys::mi_option_t = 15;

fn random(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> Var {
    let v: Vec<f32> = (0..rows * cols)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    Var::from_tensor(&Tensor::from_vec(v, (rows, cols), &Device::Cpu).expect("shape")).expect("var")
}

fn pool(c: &mut Criterion) {
    // SAFETY: before the bench's threads allocate anything.
    #[allow(unsafe_code)]
    unsafe {
        libmimalloc_sys::mi_option_set(MI_OPTION_PURGE_DELAY, -1)
    };
    let mut group = c.benchmark_group("attentive_pool");
    group.sample_size(10);
    for (n, half) in [(90_112usize, 8usize), (22_528, 32)] {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let nb: Arc<Vec<u32>> =
            Arc::new((0..n * K).map(|_| rng.random_range(0..n as u32)).collect());
        let f = random(&mut rng, n, half);
        let g = random(&mut rng, n * K, half);
        let w = random(&mut rng, 2 * half, 2 * half);
        let dout = random(&mut rng, n, 2 * half);
        let run = |backward: bool| {
            let out =
                attentive_pool(f.as_tensor(), g.as_tensor(), w.as_tensor(), &nb).expect("pools");
            if backward {
                let loss = (out * dout.as_tensor())
                    .and_then(|p| p.sum_all())
                    .expect("loss");
                loss.backward().expect("gradients");
            }
        };
        let id = format!("{n}x{}", 2 * half);
        group.bench_function(BenchmarkId::new("forward", &id), |b| b.iter(|| run(false)));
        group.bench_function(BenchmarkId::new("forward+backward", &id), |b| {
            b.iter(|| run(true))
        });
    }
    group.finish();
}

criterion_group!(benches, pool);
criterion_main!(benches);
