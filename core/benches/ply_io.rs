//! PLY read and write of synthetic scenes from bytes (the claim: a 4M-point
//! scene in well under a second; `travlab bench io` measures it with files).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use travlab_core::Role;
use travlab_core::io::ply::{read_ply, write_ply};
use travlab_core::synth::{RobotLimits, synth_scene};

fn ply_read_write(c: &mut Criterion) {
    let mut group = c.benchmark_group("ply");
    group.sample_size(10);
    for points in [10_000, 100_000, 1_000_000] {
        let scene = synth_scene(1, points, Role::Eval, &RobotLimits::default());
        let mut bytes = Vec::new();
        write_ply(&scene, &[], &mut bytes).expect("writes");
        group.throughput(Throughput::Elements(points as u64));
        group.bench_with_input(BenchmarkId::new("write", points), &scene, |b, s| {
            b.iter(|| {
                let mut out = Vec::with_capacity(bytes.len());
                write_ply(s, &[], &mut out).expect("writes");
                out
            })
        });
        group.bench_with_input(BenchmarkId::new("read", points), &bytes, |b, bytes| {
            b.iter(|| read_ply(bytes).expect("reads"))
        });
    }
    group.finish();
}

criterion_group!(benches, ply_read_write);
criterion_main!(benches);
