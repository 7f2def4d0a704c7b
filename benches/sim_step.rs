//! `Match::step` cost with every noise source on under seeded random commands (1v0, 1v1, 4v4,
//! 11v11), and the cost of one collision query (`CollisionWorld::overlapping_pairs`) of each
//! backend for 2, 3, 9 and 23 bodies.
//!
//! Run: `cargo bench --bench sim_step -- --warm-up-time 1 --measurement-time 3`.

use halffield::sim::Vec2Ext;
use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use halffield::seed::{Rng, Seed, Stream};
use halffield::sim::config::CollisionBackend;
use halffield::sim::physics::CollisionWorld;
use halffield::sim::{Command, Match, Roster, SimConfig, Vec2};

#[path = "../tests/common/mod.rs"]
mod common;
use common::roster_11v11;

/// Pre-generated command sets (cycled), so that the timing is the step alone.
const CMD_SETS: usize = 4096;

fn random_command(r: &mut Rng) -> Command {
    match r.below(20) {
        0..=9 => Command::Dash {
            power: r.uniform(-100.0, 100.0),
            dir: r.uniform(-180.0, 180.0),
        },
        10..=14 => Command::Turn {
            moment: r.uniform(-180.0, 180.0),
        },
        15..=17 => Command::Kick {
            power: r.uniform(0.0, 100.0),
            dir: r.uniform(-180.0, 180.0),
        },
        18 => Command::Tackle {
            dir: r.uniform(-180.0, 180.0),
        },
        _ => Command::Catch {
            dir: r.uniform(-180.0, 180.0),
        },
    }
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    for (name, roster) in [
        ("1v0", Roster::hfo(1, 0).unwrap()),
        ("1v1", Roster::hfo(1, 1).unwrap()),
        ("4v4", Roster::hfo(4, 4).unwrap()),
        ("11v11", roster_11v11()),
    ] {
        let n = roster.left.len() + roster.right.len();
        let mut r = Seed(7).stream(Stream::Policy, 0);
        let cmds: Vec<Vec<Command>> = (0..CMD_SETS)
            .map(|_| (0..n).map(|_| random_command(&mut r)).collect())
            .collect();
        for backend in [CollisionBackend::Pairwise, CollisionBackend::RapierPipeline] {
            let mut cfg = SimConfig::default();
            cfg.collision.backend = backend;
            let mut m = Match::new(cfg, &roster, Seed(1)).unwrap();
            let mut k = 0usize;
            let id = BenchmarkId::new(format!("{backend:?}"), name);
            g.bench_function(id, |b| {
                b.iter(|| {
                    let report = m.step(&cmds[k % CMD_SETS]).unwrap();
                    k += 1;
                    black_box(report.state.time)
                })
            });
        }
    }
    g.finish();
}

fn bench_collision_query(c: &mut Criterion) {
    let mut g = c.benchmark_group("overlapping_pairs");
    for n in [2usize, 3, 9, 23] {
        let radii: Vec<f64> = (0..n).map(|i| if i == 0 { 0.085 } else { 0.3 }).collect();
        // Bodies packed around the ball (a crowded box that grows with n), 64 configurations.
        let mut r = Seed(3).stream(Stream::Env, n as u64);
        let half = 0.5 + 0.25 * n as f64;
        let sets: Vec<Vec<Vec2>> = (0..64)
            .map(|_| {
                (0..n)
                    .map(|i| {
                        if i == 0 {
                            Vec2::new(30.0, 0.0)
                        } else {
                            Vec2::new(30.0, 0.0)
                                + Vec2::polar(r.uniform(0.0, half), r.uniform(-PI, PI))
                        }
                    })
                    .collect()
            })
            .collect();
        for backend in [CollisionBackend::Pairwise, CollisionBackend::RapierPipeline] {
            let mut w = CollisionWorld::new(backend, &radii);
            let mut k = 0usize;
            g.bench_function(BenchmarkId::new(format!("{backend:?}"), n), |b| {
                b.iter(|| {
                    let pairs = w.overlapping_pairs(&sets[k % sets.len()]).len();
                    k += 1;
                    black_box(pairs)
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_step, bench_collision_query);
criterion_main!(benches);
