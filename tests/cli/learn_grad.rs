//! Finite-difference checks of the whole assembled loss of every algorithm (policy term, value
//! and Q^d terms, entropy bonus, L2: `learn::loss::assembled_loss`), with respect to weights and
//! biases of every layer of all three networks; and closed-form checks of Adam and of the global
//! gradient-norm clip, with a descent check of one Adam step along the checked gradient.
//!
//! The states are placed away from the losses' kinks: every network parameter is drawn from
//! N(0, 0.5²) (so that no gradient is tiny), and the stored log-probs are chosen so that each
//! ratio lies in [0.85, 0.95] ∪ [1.05, 1.15] (inside the clip range ε = 0.2, away from 1) or in
//! [0.6, 0.7] ∪ [1.3, 1.4] (outside it), at least 0.05 from every clip boundary, while a central
//! difference with h = 2e-3 moves a log-ratio by about 1e-3 at most.
#![cfg(feature = "learn")]

use halffield::hfo::spec::ActionSpec;
use halffield::learn::agent::Agent;
use halffield::learn::dist::ParamDist;
use halffield::learn::loss::{BatchColumns, assembled_loss};
use halffield::learn::nn::{Adam, Cache, Grads, Mlp, ParamAt, clip_global_norm, gaussian};
use halffield::learn::{Algo, Config, PappoClip, ValueLoss};
use halffield::seed::{Rng, Seed, Stream};

const OBS: usize = 7;
const ROWS: usize = 12;

fn cfg(algo: Algo, pappo_clip: PappoClip) -> Config {
    Config {
        algo,
        pappo_clip,
        hidden: vec![6, 5],
        ent_coef: 0.3,
        l2: 0.05,
        vf_coef: 0.5,
        qd_coef: 0.5,
        clip: 0.2,
        value_loss: ValueLoss::Mse,
        ..Config::default()
    }
}

fn randomize(net: &mut Mlp, rng: &mut Rng) {
    for l in &mut net.layers {
        for v in l.w.iter_mut().chain(l.b.iter_mut()) {
            *v = 0.5 * gaussian(rng) as f32;
        }
    }
}

/// A ratio away from every kink: inside or outside the clip range, either side of 1.
fn ratio(rng: &mut Rng) -> f32 {
    let u = rng.uniform(0.0, 0.1) as f32;
    match rng.below(4) {
        0 => 0.85 + u,
        1 => 1.05 + u,
        2 => 0.6 + u,
        _ => 1.3 + u,
    }
}

fn setup(c: &Config, seed: u64) -> (Agent, BatchColumns) {
    let mut rng = Seed(seed).stream(Stream::Learner, 7);
    let mut agent = Agent::new(OBS, ActionSpec::hfo_low_level(), c, &mut rng);
    randomize(&mut agent.pol_d, &mut rng);
    randomize(&mut agent.pol_c, &mut rng);
    randomize(&mut agent.val, &mut rng);
    let (k_n, p) = (agent.n_choices(), agent.n_params());
    let obs: Vec<f32> = (0..ROWS * OBS).map(|_| gaussian(&mut rng) as f32).collect();
    let (mut cd, mut cc, mut cv) = (Cache::default(), Cache::default(), Cache::default());
    agent.pol_d.forward(&obs, ROWS, &mut cd);
    agent.pol_c.forward(&obs, ROWS, &mut cc);
    agent.val.forward(&obs, ROWS, &mut cv);
    let mut d = BatchColumns {
        obs: obs.clone(),
        act_d: Vec::new(),
        act_c: Vec::new(),
        logp_d: Vec::new(),
        logp_c: Vec::new(),
        v_old: Vec::new(),
        adv: Vec::new(),
        adv_c: Vec::new(),
        ret: Vec::new(),
    };
    let vw = agent.val.out();
    for r in 0..ROWS {
        let dist = ParamDist {
            logits: &cd.output()[r * k_n..(r + 1) * k_n],
            head: &cc.output()[r * 2 * p..(r + 1) * 2 * p],
            slots: &agent.slots,
        };
        let (k, x) = dist.sample(&mut rng);
        d.logp_d.push(dist.logp_d(k) - ratio(&mut rng).ln());
        d.logp_c.push(dist.logp_c(k, &x) - ratio(&mut rng).ln());
        d.act_d.push(k);
        d.act_c.extend_from_slice(&x);
        d.v_old
            .push(cv.output()[r * vw] + 0.1 * gaussian(&mut rng) as f32);
        // |A| ≥ 0.3 of either sign.
        let a = |rng: &mut Rng| {
            let m = rng.uniform(0.3, 1.5) as f32;
            if rng.bernoulli(0.5) { m } else { -m }
        };
        d.adv.push(a(&mut rng));
        d.adv_c.push(a(&mut rng));
        d.ret.push(gaussian(&mut rng) as f32);
    }
    (agent, d)
}

/// The network `which` (0 π^d, 1 π^c, 2 V) of `a`.
fn net(a: &mut Agent, which: usize) -> &mut Mlp {
    match which {
        0 => &mut a.pol_d,
        1 => &mut a.pol_c,
        _ => &mut a.val,
    }
}

/// The central difference `(L(θ + h) − L(θ − h)) / 2h` of the assembled loss in parameter `at`
/// of network `which` (0 π^d, 1 π^c, 2 V).
fn central_difference(
    agent: &Agent,
    c: &Config,
    data: &BatchColumns,
    which: usize,
    at: ParamAt,
) -> f64 {
    let h = 2e-3f32;
    let f = |delta: f32| {
        let mut a = agent.clone();
        *net(&mut a, which).at_mut(at) += delta;
        assembled_loss(&a, c, &data.whole()).0
    };
    (f(h) - f(-h)) / (2.0 * h as f64)
}

/// Central differences of the assembled loss against the analytic gradient, at the first, a
/// middle and the last weight and the first and last bias of every layer of every network.
fn check(algo: Algo, clip: PappoClip) {
    let c = cfg(algo, clip);
    let (agent, data) = setup(&c, 11);
    let (_, g) = assembled_loss(&agent, &c, &data.whole());
    let mut checked = 0;
    let nets = [&agent.pol_d, &agent.pol_c, &agent.val];
    for (which, gw) in g.iter().enumerate() {
        let mut nonzero = 0;
        for at in nets[which].probes() {
            let fd = central_difference(&agent, &c, &data, which, at);
            let an = gw.at(at) as f64;
            assert!(
                (fd - an).abs() <= 1e-3 + 0.02 * an.abs().max(fd.abs()),
                "{algo:?} {clip:?} net {which} layer {} {} {}: finite difference {fd}, analytic {an}",
                at.layer,
                if at.bias { "bias" } else { "weight" },
                at.index,
            );
            nonzero += usize::from(an.abs() > 1e-4);
            checked += 1;
        }
        // The probes must see real gradient (a check of zeros against zeros proves little).
        assert!(
            nonzero >= 5,
            "{algo:?} net {which}: only {nonzero} probes non-zero"
        );
    }
    assert_eq!(checked, 3 * 3 * 5);
}

/// One named test per algorithm (and PAPPO clip), each running [`check`].
macro_rules! assembled_loss_matches_finite_differences {
    ($($name:ident: $algo:expr, $clip:expr;)*) => {$(
        #[test]
        fn $name() {
            check($algo, $clip);
        }
    )*};
}

assembled_loss_matches_finite_differences! {
    ppo_assembled_loss_matches_finite_differences: Algo::Ppo, PappoClip::Factored;
    h_ppo_assembled_loss_matches_finite_differences: Algo::HPpo, PappoClip::Factored;
    pappo_factored_assembled_loss_matches_finite_differences: Algo::Pappo, PappoClip::Factored;
    pappo_printed_eq5_assembled_loss_matches_finite_differences: Algo::Pappo, PappoClip::Eq5;
    ha_ppo_assembled_loss_matches_finite_differences: Algo::HaPpo, PappoClip::Factored;
}

#[test]
fn value_clipping_and_huber_losses_match_finite_differences() {
    for vl in [ValueLoss::Clipped, ValueLoss::Huber] {
        let c = Config {
            value_loss: vl,
            ..cfg(Algo::HaPpo, PappoClip::Factored)
        };
        let (agent, data) = setup(&c, 5);
        let (_, g) = assembled_loss(&agent, &c, &data.whole());
        let last = agent.val.layers.len() - 1;
        // The V output's bias (every sample's value term) and a hidden weight.
        for (layer, bias, index) in [(last, true, 0usize), (0, false, 3)] {
            let at = ParamAt { layer, bias, index };
            let fd = central_difference(&agent, &c, &data, 2, at);
            let an = g[2].at(at) as f64;
            assert!(
                (fd - an).abs() <= 1e-3 + 0.02 * an.abs(),
                "{vl:?} layer {layer}: {fd} vs {an}"
            );
        }
    }
}

/// Adam's bias-corrected first step is `−lr · g / (|g| + ε)` per entry; with a constant gradient
/// every later step is the same (m̂ = g, v̂ = g² exactly in exact arithmetic).
#[test]
fn adam_steps_match_the_closed_form() {
    let mut rng = Seed(2).stream(Stream::Learner, 0);
    let mut net = Mlp::new(&[3, 4, 2], 1.0, &mut rng);
    let mut g = net.zero_grads();
    for (w, b) in &mut g.layers {
        for v in w.iter_mut().chain(b.iter_mut()) {
            *v = gaussian(&mut rng) as f32 * 0.1;
        }
    }
    let mut adam = Adam::new(&net);
    let lr = 1e-3f32;
    for step in 0..3 {
        let before = net.clone();
        adam.step(&mut net, &g, lr);
        for (li, (gw, gb)) in g.layers.iter().enumerate() {
            let (lb, la) = (&before.layers[li], &net.layers[li]);
            for (j, gv) in gw.iter().enumerate() {
                let want = -lr * gv / (gv.abs() + adam.eps);
                let got = la.w[j] - lb.w[j];
                assert!(
                    (got - want).abs() <= 1e-3 * want.abs() + 1e-8,
                    "step {step} layer {li} w{j}: {got} vs {want}"
                );
            }
            for (j, gv) in gb.iter().enumerate() {
                let want = -lr * gv / (gv.abs() + adam.eps);
                let got = la.b[j] - lb.b[j];
                assert!((got - want).abs() <= 1e-3 * want.abs() + 1e-8);
            }
        }
    }
    assert_eq!(adam.t, 3);
}

fn flat(g: &Grads) -> Vec<f64> {
    g.layers
        .iter()
        .flat_map(|(w, b)| w.iter().chain(b))
        .map(|&v| v as f64)
        .collect()
}

/// The clip is global: one factor `max / ‖(g_d, g_c, g_V)‖` for all three networks (not one per
/// network), the returned norm is the norm before clipping, and a norm under the limit is left
/// alone. The gradient it clips is the assembled loss's (checked above against finite
/// differences); one Adam step along the clipped gradient lowers the assembled loss.
#[test]
fn global_clip_is_one_factor_over_all_networks_and_adam_descends() {
    let c = cfg(Algo::HaPpo, PappoClip::Factored);
    let (mut agent, data) = setup(&c, 3);
    let (l0, g) = assembled_loss(&agent, &c, &data.whole());
    let all: Vec<f64> = g.iter().flat_map(flat).collect();
    let norm = all.iter().map(|v| v * v).sum::<f64>().sqrt();
    let max = norm / 3.0;
    let [mut gd, mut gc, mut gv] = g.clone();
    let got = clip_global_norm(&mut [&mut gd, &mut gc, &mut gv], max);
    assert!((got - norm).abs() <= 1e-6 * norm, "{got} vs {norm}");
    let after: Vec<f64> = [&gd, &gc, &gv].into_iter().flat_map(flat).collect();
    let n_after = after.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((n_after - max).abs() <= 1e-5 * max, "{n_after} vs {max}");
    let s = max / (norm + 1e-6);
    for (a, b) in after.iter().zip(&all) {
        assert!((a - s * b).abs() <= 1e-6 * b.abs() + 1e-9);
    }
    // Per-network clipping would have scaled the networks differently.
    let per: Vec<f64> = g
        .iter()
        .map(|x| flat(x).iter().map(|v| v * v).sum::<f64>().sqrt())
        .collect();
    assert!(per.iter().any(|p| (p - per[0]).abs() > 1e-3 * per[0]));
    // Under the limit: unchanged.
    let [mut hd, mut hc, mut hv] = g.clone();
    clip_global_norm(&mut [&mut hd, &mut hc, &mut hv], 2.0 * norm);
    assert_eq!([hd, hc, hv], g);
    // One small Adam step per network along the clipped gradient lowers the loss.
    let mut adams = [
        Adam::new(&agent.pol_d),
        Adam::new(&agent.pol_c),
        Adam::new(&agent.val),
    ];
    adams[0].step(&mut agent.pol_d, &gd, 1e-4);
    adams[1].step(&mut agent.pol_c, &gc, 1e-4);
    adams[2].step(&mut agent.val, &gv, 1e-4);
    let (l1, _) = assembled_loss(&agent, &c, &data.whole());
    assert!(l1 < l0, "Adam step did not descend: {l0} → {l1}");
}
