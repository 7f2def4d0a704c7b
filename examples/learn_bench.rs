//! The deps.md tensor-library workload on the learner's hand-written MLP: policy MLP
//! 59-256-256-8 and value MLP 59-256-256-1 (ReLU, f32); one update = forward both on a batch of
//! 64, backward, one Adam step each; acting = policy forward of batch 1 and 16. Medians (µs).
//!
//! `cargo run --release --features learn --example learn_bench`

use std::time::Instant;

use halffield::learn::nn::{Adam, Cache, Mlp, clip_global_norm, gaussian};
use halffield::seed::{Seed, Stream};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let mut rng = Seed(0).stream(Stream::Learner, 0);
    let mut pol = Mlp::new(&[59, 256, 256, 8], 0.01, &mut rng);
    let mut val = Mlp::new(&[59, 256, 256, 1], 1.0, &mut rng);
    let (mut ap, mut av) = (Adam::new(&pol), Adam::new(&val));
    let (mut gp, mut gv) = (pol.zero_grads(), val.zero_grads());
    let x: Vec<f32> = (0..64 * 59).map(|_| gaussian(&mut rng) as f32).collect();
    let dyp: Vec<f32> = (0..64 * 8)
        .map(|_| gaussian(&mut rng) as f32 * 0.01)
        .collect();
    let dyv: Vec<f32> = (0..64).map(|_| gaussian(&mut rng) as f32 * 0.01).collect();
    let (mut cp, mut cv) = (Cache::default(), Cache::default());
    let mut upd = Vec::new();
    for i in 0..2200 {
        let t = Instant::now();
        pol.forward(&x, 64, &mut cp);
        val.forward(&x, 64, &mut cv);
        gp.zero();
        gv.zero();
        pol.backward(&cp, &dyp, &mut gp);
        val.backward(&cv, &dyv, &mut gv);
        clip_global_norm(&mut [&mut gp, &mut gv], 0.5);
        ap.step(&mut pol, &gp, 1e-4);
        av.step(&mut val, &gv, 1e-4);
        if i >= 200 {
            upd.push(t.elapsed().as_secs_f64() * 1e6);
        }
    }
    // Breakdown of one update (medians, µs).
    let (mut tf, mut tb, mut ta) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..500 {
        let t = Instant::now();
        pol.forward(&x, 64, &mut cp);
        val.forward(&x, 64, &mut cv);
        tf.push(t.elapsed().as_secs_f64() * 1e6);
        let t = Instant::now();
        gp.zero();
        gv.zero();
        pol.backward(&cp, &dyp, &mut gp);
        val.backward(&cv, &dyv, &mut gv);
        tb.push(t.elapsed().as_secs_f64() * 1e6);
        let t = Instant::now();
        clip_global_norm(&mut [&mut gp, &mut gv], 0.5);
        ap.step(&mut pol, &gp, 1e-4);
        av.step(&mut val, &gv, 1e-4);
        ta.push(t.elapsed().as_secs_f64() * 1e6);
    }
    println!(
        "breakdown: forward {:.0} µs, backward {:.0} µs, clip + Adam {:.0} µs",
        median(tf),
        median(tb),
        median(ta)
    );
    let act = |n: usize| {
        let xs = &x[..n * 59];
        let mut c = Cache::default();
        let mut v = Vec::new();
        for i in 0..5500 {
            let t = Instant::now();
            pol.forward(xs, n, &mut c);
            std::hint::black_box(c.output());
            if i >= 500 {
                v.push(t.elapsed().as_secs_f64() * 1e6);
            }
        }
        median(v)
    };
    let (a1, a16) = (act(1), act(16));
    println!(
        "hand-written MLP (matrixmultiply sgemm, 1 thread): update batch 64 {:.0} µs, act batch 1 {:.1} µs, act batch 16 {:.1} µs",
        median(upd),
        a1,
        a16
    );
}
