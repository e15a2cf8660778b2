//! Environment-steps per second of the batched stepper (no Python).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use env_core::{BatchEnv, Params, StepOutput};

fn batch_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("batch_step");
    group.sample_size(10);
    for threads in [1usize, 2] {
        for n in [1usize, 64, 1024, 16384] {
            let mut env = BatchEnv::new(Params::auv(), n, 0).unwrap();
            env.set_threads(threads).unwrap();
            let mut out = StepOutput::new(&env);
            let actions: Vec<f64> = (0..2 * n).map(|k| if k % 2 == 0 { 0.5 } else { -0.3 }).collect();
            group.throughput(Throughput::Elements(n as u64));
            group.bench_with_input(BenchmarkId::new(format!("threads{threads}"), n), &n, |b, _| {
                b.iter(|| env.step(&actions, out.buffers()).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, batch_step);
criterion_main!(benches);
