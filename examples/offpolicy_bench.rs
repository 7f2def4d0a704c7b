//! The off-policy learners' tensor-library workload on the hand-written MLPs (`learn::nn`):
//! one SAC-sized update and one MP-DQN update, medians of many calls (µs). The same workload
//! on burn is `benches/burn_offpolicy/` (a standalone crate); the figures are in
//! `docs/learn_bench.md`.
//!
//! - **SAC** (forward/backward cost only): batch 256, observation 59, action 4; actor
//!   59-256-256-8 (mean and log-std), twin critics 63-256-256-1 and their targets. One update =
//!   actor forward on s′, both target critics on (s′, a′); both critics forward and backward on
//!   (s, a) and an Adam step each; actor forward on s, both critics forward on (s, π(s)), their
//!   input gradients ∂Q/∂a, the actor's backward and Adam step (Polyak on both targets timed
//!   apart, as the burn version leaves it out).
//! - **MP-DQN**: batch 128, observation 59, HFO's 3 low-level actions with 5 parameters,
//!   [256, 128, 64] networks: [`PdqnAgent::update`] (targets with 3 passes, Q loss, parameter
//!   loss through the Q network's input gradient, Adam, Polyak).
//!
//! `cargo run --release --all-features --example offpolicy_bench [ITERS]`

#[path = "support/timing.rs"]
mod timing;

use halffield::learn::nn::{Adam, Cache, Mlp, clip_global_norm, gaussian};
use halffield::learn::pdqn::PdqnAgent;
use halffield::learn::replay::Sample;
use halffield::learn::target::polyak;
use halffield::learn::td::UpdateParams;
use halffield::seed::{Seed, Stream};
use timing::{Stamp, Timings, iters_arg};

fn main() {
    let iters = iters_arg(300);
    let mut rng = Seed(0).stream(Stream::Learner, 0);
    let (n, d, a) = (256usize, 59usize, 4usize);
    let mut actor = Mlp::new(&[d, 256, 256, 2 * a], 0.01, &mut rng);
    let mut q1 = Mlp::new(&[d + a, 256, 256, 1], 1.0, &mut rng);
    let mut q2 = Mlp::new(&[d + a, 256, 256, 1], 1.0, &mut rng);
    let (mut q1t, mut q2t) = (q1.clone(), q2.clone());
    let (mut aa, mut a1, mut a2) = (Adam::new(&actor), Adam::new(&q1), Adam::new(&q2));
    let s: Vec<f32> = (0..n * d).map(|_| gaussian(&mut rng) as f32).collect();
    let s2: Vec<f32> = (0..n * d).map(|_| gaussian(&mut rng) as f32).collect();
    let act: Vec<f32> = (0..n * a).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
    let cat = |s: &[f32], a_: &[f32]| -> Vec<f32> {
        let mut v = Vec::with_capacity(n * (d + a));
        for i in 0..n {
            v.extend_from_slice(&s[i * d..(i + 1) * d]);
            v.extend_from_slice(&a_[i * a..(i + 1) * a]);
        }
        v
    };
    let (mut sac, mut sac_polyak) = (Timings::new(20), Timings::new(20));
    let (mut ca, mut c1, mut c2) = (Cache::default(), Cache::default(), Cache::default());
    for _ in 0..iters + 20 {
        let start = Stamp::now();
        // Target: a' = tanh(mean + std·ε) from the actor, min of the target critics.
        actor.forward(&s2, n, &mut ca);
        let a2_: Vec<f32> = ca
            .output()
            .chunks(2 * a)
            .flat_map(|r| (0..a).map(move |j| (r[j] + r[a + j].exp() * 0.1).tanh()))
            .collect();
        let x2 = cat(&s2, &a2_);
        q1t.forward(&x2, n, &mut c1);
        q2t.forward(&x2, n, &mut c2);
        let y: Vec<f32> = c1
            .output()
            .iter()
            .zip(c2.output())
            .map(|(u, v)| 0.99 * u.min(*v))
            .collect();
        // Critics.
        let x = cat(&s, &act);
        q1.forward(&x, n, &mut c1);
        q2.forward(&x, n, &mut c2);
        // ∂(mean squared TD error / 2)/∂Q of a critic's outputs.
        let td_grad = |c: &Cache| -> Vec<f32> {
            c.output()
                .iter()
                .zip(&y)
                .map(|(q, y)| (q - y) / n as f32)
                .collect()
        };
        let (d1, d2) = (td_grad(&c1), td_grad(&c2));
        let (mut g1, mut g2) = (q1.zero_grads(), q2.zero_grads());
        q1.backward(&c1, &d1, &mut g1);
        q2.backward(&c2, &d2, &mut g2);
        clip_global_norm(&mut [&mut g1, &mut g2], 10.0);
        a1.step(&mut q1, &g1, 3e-4);
        a2.step(&mut q2, &g2, 3e-4);
        // Actor: maximise min Q(s, π(s)) through ∂Q/∂a.
        actor.forward(&s, n, &mut ca);
        let pa: Vec<f32> = ca
            .output()
            .chunks(2 * a)
            .flat_map(|r| (0..a).map(move |j| r[j].tanh()))
            .collect();
        let xp = cat(&s, &pa);
        q1.forward(&xp, n, &mut c1);
        q2.forward(&xp, n, &mut c2);
        let dq = vec![-1.0 / n as f32; n];
        let (mut dx1, mut dx2) = (Vec::new(), Vec::new());
        q1.input_grad(&c1, &dq, &mut dx1);
        q2.input_grad(&c2, &dq, &mut dx2);
        let mut dy = vec![0f32; n * 2 * a];
        for i in 0..n {
            for j in 0..a {
                let w = d + a;
                let g = 0.5 * (dx1[i * w + d + j] + dx2[i * w + d + j]);
                let th = pa[i * a + j];
                dy[i * 2 * a + j] = g * (1.0 - th * th);
            }
        }
        let mut ga = actor.zero_grads();
        actor.backward(&ca, &dy, &mut ga);
        aa.step(&mut actor, &ga, 3e-4);
        let before_polyak = Stamp::now();
        polyak(&mut q1t, &q1, 0.005).ok();
        polyak(&mut q2t, &q2, 0.005).ok();
        sac.record(start, before_polyak);
        sac_polyak.record(before_polyak, Stamp::now());
    }
    // MP-DQN.
    let mut agent = PdqnAgent::new(
        d,
        vec![vec![0, 1], vec![2], vec![3, 4]],
        &[256, 128, 64],
        true,
        &mut rng,
    );
    let b = 128;
    let sample = Sample {
        n: b,
        idx: (0..b).collect(),
        obs: (0..b * d).map(|_| gaussian(&mut rng) as f32).collect(),
        act_d: (0..b).map(|i| i % 3).collect(),
        act_c: (0..b * 5).map(|_| rng.uniform(-1.0, 1.0) as f32).collect(),
        reward: (0..b).map(|_| gaussian(&mut rng) as f32).collect(),
        discount: vec![0.99; b],
        next_obs: (0..b * d).map(|_| gaussian(&mut rng) as f32).collect(),
    };
    let mut mp = Timings::new(20);
    for _ in 0..iters * 2 + 20 {
        let start = Stamp::now();
        std::hint::black_box(agent.update(
            &sample,
            &UpdateParams {
                lr: 1e-3,
                actor_lr: 1e-4,
                kappa: 1.0,
                max_grad_norm: 10.0,
                tau: 0.005,
                sync_every: 1,
            },
        ));
        mp.record(start, Stamp::now());
    }
    println!(
        "hand-written nn: SAC update (batch 256, [256, 256], twin critics) wall {:.0} µs, CPU {:.0} µs (+ Polyak of both targets {:.0} µs wall); MP-DQN update (batch 128, [256, 128, 64], 3 passes, Polyak included) wall {:.0} µs, CPU {:.0} µs (medians of {} and {} updates)",
        sac.wall(),
        sac.cpu(),
        sac_polyak.wall(),
        mp.wall(),
        mp.cpu(),
        iters,
        iters * 2
    );
}
