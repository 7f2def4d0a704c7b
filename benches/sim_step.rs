//! `Match::step` cost with noise on under seeded random commands, 1 player + ball.
//!
//! Why: the simulation core's per-step cost is the floor of every env's throughput.
//! Run: `cargo bench --bench sim_step`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use halffield::seed::{Seed, Stream};
use halffield::sim::{Command, Match, Roster, SimConfig};

fn step_1v0(c: &mut Criterion) {
    let mut m = Match::new(SimConfig::default(), &Roster::hfo(1, 0).unwrap(), Seed(1)).unwrap();
    let mut r = Seed(2).stream(Stream::Policy, 0);
    let cmds: Vec<Command> = (0..4096)
        .map(|_| match r.below(3) {
            0 => Command::Dash {
                power: r.uniform(-100.0, 100.0),
                dir: r.uniform(-180.0, 180.0),
            },
            1 => Command::Turn {
                moment: r.uniform(-180.0, 180.0),
            },
            _ => Command::Kick {
                power: r.uniform(0.0, 100.0),
                dir: r.uniform(-180.0, 180.0),
            },
        })
        .collect();
    let mut k = 0;
    c.bench_function("sim_step/1v0_noise_on", |b| {
        b.iter(|| {
            k = (k + 1) % cmds.len();
            black_box(m.step(&cmds[k..k + 1]).map(|r| r.state.time).ok())
        })
    });
}

criterion_group!(benches, step_1v0);
criterion_main!(benches);
