//! Neighbour search: the 16 nearest neighbours of every point of a
//! synthetic scene, tree build and query (the claim: under 5 s per 4M
//! points on 2 cores; `travlab bench knn` measures the 4M-point case).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use travlab_core::Role;
use travlab_core::spatial::{K, knn, tree};
use travlab_core::synth::{RobotLimits, synth_scene};

fn knn_of_every_point(c: &mut Criterion) {
    let mut group = c.benchmark_group("knn16");
    group.sample_size(10);
    for points in [10_000, 100_000, 1_000_000] {
        // Scenes come spatially ordered (Morton), as travlab writes them.
        let scene = synth_scene(1, points, Role::Eval, &RobotLimits::default());
        let positions = &scene.positions_m;
        group.throughput(Throughput::Elements(points as u64));
        group.bench_with_input(BenchmarkId::new("build", points), positions, |b, p| {
            b.iter(|| tree(p))
        });
        let t = tree(positions);
        group.bench_with_input(BenchmarkId::new("query", points), positions, |b, p| {
            b.iter(|| knn(&t, p, K))
        });
    }
    group.finish();
}

criterion_group!(benches, knn_of_every_point);
criterion_main!(benches);
