//! `VecEnv::step` of 64 `empty-goal` envs on 1 and 2 threads, random actions drawn beforehand
//! (4,096 action sets, cycled), so the timing is the envs and the threads' handoff alone. The
//! throughput is in env steps (64 per iteration).
//!
//! Run: `cargo bench --features parallel --bench vec_env -- --warm-up-time 2 --measurement-time 5`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use halffield::hfo::{Action, TaskConfig, VecEnv};
use halffield::seed::{Seed, Stream};

#[path = "../tests/common/mod.rs"]
mod common;
use common::random_action;

const ENVS: usize = 64;
const SETS: usize = 4096;

fn bench_vec_env(c: &mut Criterion) {
    let task = TaskConfig::preset("empty-goal").expect("preset");
    let mut r = Seed(11).stream(Stream::Policy, 0);
    let table: Vec<Action> = (0..SETS * ENVS).map(|_| random_action(&mut r)).collect();
    let mut g = c.benchmark_group("vec_env_step");
    g.throughput(Throughput::Elements(ENVS as u64));
    for threads in [1usize, 2] {
        let mut v = VecEnv::new(&task, ENVS, threads).expect("VecEnv");
        v.reset(Some(0)).expect("reset");
        let mut k = 0usize;
        g.bench_function(BenchmarkId::new("empty-goal-64", threads), |b| {
            b.iter(|| {
                let acts = &table[(k % SETS) * ENVS..(k % SETS + 1) * ENVS];
                k += 1;
                v.step(acts).expect("step");
                black_box(v.rewards()[0])
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_vec_env);
criterion_main!(benches);
