//! DDPG (Lillicrap et al. 2016): a deterministic actor μ(s) = tanh(net(s)) ascends Q(s, μ(s));
//! the critic regresses on `y = r + γ (1 − done) Q'(s', μ'(s'))` from the target networks.
//!
//! # How it works
//! One [`update`]: the critic's squared-error step ([`crate::learn::ac::core::critic_step`]),
//! then the actor's step on `L = −mean Q(s, tanh(u(s)))` with `∂L/∂u = −∂Q/∂a · (1 − a²) / n`
//! ([`actor_loss_grad`]), then Polyak moves of both targets. (The mechanism of the paper's
//! Algorithm 1; written from it, not from an implementation.)

use crate::learn::ac::core::{self, concat, forward, input_grad, param_grad};
use crate::learn::ac::{AcLearner, UpdateStats, clip};
use crate::learn::nn::{Cache, Grads, Mlp};
use crate::learn::replay::Sample;
use crate::learn::target::polyak;

/// The deterministic actor's loss `−mean Q(s, tanh(actor(s)))` on `n` scaled observations and its
/// gradient with respect to the actor's parameters.
pub fn actor_loss_grad(actor: &Mlp, critic: &Mlp, obs: &[f32], n: usize) -> (f64, Grads) {
    let mut ca = Cache::default();
    actor.forward(obs, n, &mut ca);
    let a: Vec<f32> = ca.output().iter().map(|v| v.tanh()).collect();
    let (gq, q) = dq_da(critic, obs, &a, n);
    let ad = a.len() / n;
    let du: Vec<f32> = (0..a.len())
        .map(|i| -gq[i] * (1.0 - a[i] * a[i]) / n as f32)
        .collect();
    let loss = -q.iter().map(|&v| f64::from(v)).sum::<f64>() / n as f64;
    debug_assert_eq!(du.len(), n * ad);
    (loss, param_grad(actor, &ca, &du))
}

/// `∂Q/∂a` `[n][act]` and `Q` `[n]` of `critic` at `(obs, a)`.
pub fn dq_da(critic: &Mlp, obs: &[f32], a: &[f32], n: usize) -> (Vec<f32>, Vec<f32>) {
    let x = concat(obs, a, n);
    let mut cq = Cache::default();
    critic.forward(&x, n, &mut cq);
    let q = cq.output().to_vec();
    let gx = input_grad(critic, &cq, &vec![1.0; n]);
    let (od, ad) = (obs.len() / n, a.len() / n);
    let mut g = Vec::with_capacity(n * ad);
    for r in 0..n {
        g.extend_from_slice(&gx[r * (od + ad) + od..(r + 1) * (od + ad)]);
    }
    (g, q)
}

/// The TD target `r + γ (1 − done) q_next` per row (the replay stores the discount `γ (1 − done)`).
pub fn td_target(b: &Sample, q_next: &[f32]) -> Vec<f32> {
    (0..b.n)
        .map(|i| b.reward[i] + b.discount[i] * q_next[i])
        .collect()
}

/// One DDPG update (see the module doc).
pub fn update(l: &mut AcLearner, b: &Sample) -> UpdateStats {
    update_with(l, b, f32::tanh, actor_loss_grad)
}

/// The actor's loss and its parameter gradient, given the actor, the critic, the observations
/// and the row count.
pub(crate) type ActorGrad = fn(&Mlp, &Mlp, &[f32], usize) -> (f64, Grads);

/// The deterministic actor–critic update DDPG and PA-DDPG share: the critic regresses onto
/// `r + γ(1 − done)·Q'(s', bound(μ'(s')))`, the actor ascends Q by `actor_grad`, both targets follow
/// by Polyak averaging. `bound` maps the target actor's raw output into the action box (DDPG's
/// tanh; PA-DDPG's clamp, since its outputs are kept in bounds by inverting gradients).
pub(crate) fn update_with(
    l: &mut AcLearner,
    b: &Sample,
    bound: fn(f32) -> f32,
    actor_grad: ActorGrad,
) -> UpdateStats {
    let n = b.n;
    let cfg = l.cfg.clone();
    let a_next: Vec<f32> = forward(&l.actor_t, &b.next_obs, n)
        .iter()
        .map(|&v| bound(v))
        .collect();
    let q_next = forward(&l.critics_t[0], &concat(&b.next_obs, &a_next, n), n);
    let y = td_target(b, &q_next);
    let x = concat(&b.obs, &b.act_c, n);
    let critic_loss = core::critic_step(
        &mut l.agent.critics[0],
        &mut l.adam_critics[0],
        &x,
        &y,
        n,
        cfg.lr_critic,
    );
    let (actor_loss, mut g) = actor_grad(&l.agent.actor, &l.agent.critics[0], &b.obs, n);
    clip(&mut g, cfg.max_grad_norm);
    l.adam_actor.step(&mut l.agent.actor, &g, cfg.lr_actor);
    polyak(&mut l.actor_t, &l.agent.actor, cfg.tau).ok();
    polyak(&mut l.critics_t[0], &l.agent.critics[0], cfg.tau).ok();
    UpdateStats {
        critic_loss,
        actor_loss,
        q_mean: -actor_loss,
        ..UpdateStats::default()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::learn::nn::ParamAt;
    use crate::seed::Rng;

    /// Central finite differences of `f` along `picks` random parameters of `net` against `g`.
    /// A parameter whose forward and backward one-sided differences disagree has a ReLU kink
    /// within h of it (the central difference is then meaningless): it is redrawn, at most 10×
    /// `picks` draws in all.
    /// A replay of `n` non-terminal transitions `(s, a, r, s)` (discount 0.99) whose rows
    /// `row()` gives as `(s, a, r)`.
    pub(crate) fn replay_of(
        n: usize,
        (obs_dim, act_dim): (usize, usize),
        mut row: impl FnMut() -> (Vec<f32>, Vec<f32>, f32),
    ) -> crate::learn::replay::ReplayBuffer {
        let mut r = crate::learn::replay::ReplayBuffer::new(n, obs_dim, act_dim).unwrap();
        for _ in 0..n {
            let (o, a, reward) = row();
            r.push(&crate::learn::replay::Transition {
                obs: &o,
                act_d: 0,
                act_c: &a,
                reward,
                discount: 0.99,
                next_obs: &o,
            })
            .unwrap();
        }
        r
    }

    pub(crate) fn check_fd(net: &Mlp, g: &Grads, f: impl Fn(&Mlp) -> f64, picks: usize) {
        let mut rng = Rng::from_key(99);
        let f0 = f(net);
        let mut checked = 0;
        for _ in 0..10 * picks {
            if checked == picks {
                break;
            }
            let li = rng.below(net.layers.len() as u64) as usize;
            let bias = rng.bernoulli(0.3);
            let len = if bias {
                net.layers[li].b.len()
            } else {
                net.layers[li].w.len()
            };
            let k = rng.below(len as u64) as usize;
            let at = ParamAt {
                layer: li,
                bias,
                index: k,
            };
            let h = 1e-3f32;
            let (fp, fm) = (f(&net.nudged(at, h)), f(&net.nudged(at, -h)));
            let (fwd, bwd) = ((fp - f0) / f64::from(h), (f0 - fm) / f64::from(h));
            if (fwd - bwd).abs() > 1e-2 * (1.0 + fwd.abs()) {
                continue;
            }
            let fd = (fp - fm) / (2.0 * f64::from(h));
            let an = f64::from(g.at(at));
            assert!(
                (fd - an).abs() <= 2e-3 * (1.0 + fd.abs().max(an.abs())) + 1e-4,
                "layer {li} {} {k}: finite difference {fd} vs analytic {an}",
                if bias { "b" } else { "w" }
            );
            checked += 1;
        }
        assert_eq!(checked, picks, "too many parameters next to a ReLU kink");
    }

    pub(crate) fn nets(obs: usize, act: usize, actor_out: usize) -> (Mlp, Mlp, Vec<f32>) {
        let mut rng = Rng::from_key(5);
        // Output gain 1 (not the training 0.01) so the gradients are not vanishingly small.
        let actor = Mlp::new(&[obs, 16, 16, actor_out], 1.0, &mut rng);
        let critic = Mlp::new(&[obs + act, 16, 16, 1], 1.0, &mut rng);
        let x = (0..8 * obs)
            .map(|_| rng.uniform(-1.0, 1.0) as f32)
            .collect();
        (actor, critic, x)
    }

    #[test]
    fn actor_gradient_matches_finite_differences() {
        let (actor, critic, obs) = nets(3, 2, 2);
        let (_, g) = actor_loss_grad(&actor, &critic, &obs, 8);
        check_fd(&actor, &g, |a| actor_loss_grad(a, &critic, &obs, 8).0, 40);
    }

    #[test]
    fn critic_gradient_matches_finite_differences() {
        let (_, critic, _) = nets(3, 2, 2);
        let mut rng = Rng::from_key(11);
        let x: Vec<f32> = (0..8 * 5).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
        let y: Vec<f32> = (0..8).map(|_| rng.uniform(-2.0, 2.0) as f32).collect();
        let loss = |q: &Mlp| core::mse_grad(&forward(q, &x, 8), &y).1;
        let mut c = Cache::default();
        critic.forward(&x, 8, &mut c);
        let (dy, _) = core::mse_grad(c.output(), &y);
        let g = param_grad(&critic, &c, &dy);
        check_fd(&critic, &g, loss, 40);
    }

    #[test]
    fn td_target_bootstraps_only_non_terminal_rows() {
        let b = Sample {
            n: 2,
            reward: vec![1.0, 2.0],
            discount: vec![0.5, 0.0],
            ..Sample::default()
        };
        assert_eq!(td_target(&b, &[10.0, 10.0]), vec![6.0, 2.0]);
    }
}
