//! Whole-scene inference (grid sub-sampling, neighbourhoods, the fused
//! network, projection back to every point) with the default architecture
//! (the claim: a 4M-point scene in under 20 s on 2 cores; `travlab bench
//! infer` measures that case and its peak memory).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::SeedableRng;
use travlab_core::Role;
use travlab_core::infer::predict;
use travlab_core::synth::{RobotLimits, synth_scene};
use travlab_core::train::init::seeded_init;
use travlab_core::train::{Model, TrainConfig};

fn infer_scene(c: &mut Criterion) {
    let model = Model::new(TrainConfig::default()).expect("a model");
    seeded_init(
        &model.varmap,
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(1),
    )
    .expect("init");
    let mut group = c.benchmark_group("infer");
    group.sample_size(10);
    for points in [100_000, 400_000] {
        let scene = synth_scene(3, points, Role::Eval, &RobotLimits::default());
        group.throughput(Throughput::Elements(points as u64));
        group.bench_with_input(BenchmarkId::new("scene", points), &scene, |b, s| {
            b.iter(|| predict(&model, &s.positions_m, s.intensity.as_deref()).expect("predicts"))
        });
    }
    group.finish();
}

criterion_group!(benches, infer_scene);
criterion_main!(benches);
