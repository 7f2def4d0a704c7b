//! The off-policy learners' updates: finite-difference checks of every loss's gradients, the TD
//! targets against hand computations, target-network behaviour, MP-DQN's pass independence,
//! inverting gradients; smoke runs (bit-reproducible, checkpoint round trip, `eval`).
#![cfg(feature = "learn")]

use crate::common::{RUN_FILES, assert_files, cli, eval_checkpoint_json, train_cli};
use halffield::agents::PolicyInput;
use halffield::hfo::{Env, TaskConfig};
use halffield::learn::dqn::DqnAgent;
use halffield::learn::invert::invert_gradients;
use halffield::learn::nn::{Cache, Grads, Mlp, gaussian};
use halffield::learn::offpolicy::{OffTrainer, Saved, high_level_actions, train_off};
use halffield::learn::pdqn::PdqnAgent;
use halffield::learn::replay::Sample;
use halffield::learn::td::UpdateParams;
use halffield::learn::train::{Metrics, RowTrainer};
use halffield::learn::{Algo, Config};
use halffield::seed::{Rng, Seed, Stream};

fn rng(k: u64) -> Rng {
    Seed(11).stream(Stream::Learner, k)
}

/// Update parameters with Huber κ = 1 and a gradient clip of 10.
fn params(lr: f32, actor_lr: f32, tau: f32, sync_every: u64) -> UpdateParams {
    UpdateParams {
        lr,
        actor_lr,
        kappa: 1.0,
        max_grad_norm: 10.0,
        tau,
        sync_every,
    }
}

fn sample(n: usize, d: usize, k: usize, p: usize, r: &mut Rng) -> Sample {
    Sample {
        n,
        idx: (0..n).collect(),
        obs: (0..n * d).map(|_| gaussian(r) as f32).collect(),
        act_d: (0..n).map(|i| i % k).collect(),
        act_c: (0..n * p).map(|_| r.uniform(-1.0, 1.0) as f32).collect(),
        reward: (0..n).map(|_| gaussian(r) as f32).collect(),
        discount: (0..n).map(|i| if i % 4 == 3 { 0.0 } else { 0.9 }).collect(),
        next_obs: (0..n * d).map(|_| gaussian(r) as f32).collect(),
    }
}

/// Central differences of `loss` in a few weights and biases of every layer of `net` (the
/// network `pick` selects inside a clone of `base`) against the analytic gradient `grads` writes
/// into zeroed gradients of that network. A
/// coordinate whose differences at steps h and h/4 disagree sits on a kink (a ReLU or the
/// Huber threshold crossed inside the step) and is skipped; at most one in five may be.
fn fd_check<A: Clone>(
    base: &A,
    pick: fn(&mut A) -> &mut Mlp,
    grads: impl Fn(&A, &mut Grads),
    loss: impl Fn(&A) -> f64,
    what: &str,
) {
    let h = 1e-3f32;
    let mut probe = base.clone();
    let mut g = pick(&mut probe).zero_grads();
    grads(base, &mut g);
    let (mut checked, mut skipped) = (0, 0);
    for at in pick(&mut probe).probes() {
        let diff = |h: f32| {
            let mut p = base.clone();
            let mut m = base.clone();
            *pick(&mut p).at_mut(at) += h;
            *pick(&mut m).at_mut(at) -= h;
            (loss(&p) - loss(&m)) / (2.0 * h as f64)
        };
        let (fd, fd4) = (diff(h), diff(h / 4.0));
        if (fd - fd4).abs() > 2e-3 + 1e-2 * fd.abs() {
            skipped += 1;
            continue;
        }
        let an = g.at(at) as f64;
        let tol = 2e-3 + 2e-2 * an.abs().max(fd.abs());
        assert!(
            (fd - an).abs() <= tol,
            "{what}: layer {} {} [{}]: finite difference {fd:.6} vs analytic {an:.6}",
            at.layer,
            if at.bias { "b" } else { "w" },
            at.index
        );
        checked += 1;
    }
    assert!(
        checked >= 10 && skipped * 5 <= checked + skipped,
        "{what}: {skipped} kinks"
    );
}

#[test]
fn dqn_family_td_loss_gradients_match_finite_differences() {
    for (double, dueling) in [(false, false), (true, false), (false, true), (true, true)] {
        for kappa in [1.0f32, 0.0] {
            let mut r = rng(1);
            let a = DqnAgent::new(6, 4, &[8, 7], double, dueling, &mut r);
            let s = sample(10, 6, 4, 0, &mut r);
            let y = a.targets(&s);
            fd_check(
                &a,
                |a: &mut DqnAgent| &mut a.q,
                |a, g| {
                    a.loss_grads(&s, &y, kappa, g);
                },
                |a| a.loss(&s, &y, kappa),
                &format!("dqn double={double} dueling={dueling} kappa={kappa}"),
            );
        }
    }
}

fn q_rows(a: &DqnAgent, net: &Mlp, obs: &[f32], n: usize) -> Vec<f32> {
    let (mut c, mut q) = (Cache::default(), Vec::new());
    a.q_values(net, obs, n, &mut c, &mut q);
    q
}

#[test]
fn dqn_targets_match_hand_computation_and_dueling_centres_advantages() {
    let mut r = rng(2);
    for double in [false, true] {
        let mut a = DqnAgent::new(5, 3, &[6], double, false, &mut r);
        // A target network different from the online one.
        a.target = Mlp::new(&[5, 6, 3], 1.0, &mut r);
        let s = sample(6, 5, 3, 0, &mut r);
        let y = a.targets(&s);
        let qt = q_rows(&a, &a.target, &s.next_obs, 6);
        let qo = q_rows(&a, &a.q, &s.next_obs, 6);
        let argmax = |v: &[f32]| (0..v.len()).fold(0, |b, i| if v[i] > v[b] { i } else { b });
        for i in 0..6 {
            let rt = &qt[i * 3..(i + 1) * 3];
            let pick = if double {
                argmax(&qo[i * 3..(i + 1) * 3])
            } else {
                argmax(rt)
            };
            let want = s.reward[i] + s.discount[i] * rt[pick];
            assert!((y[i] - want).abs() < 1e-5, "double={double} row {i}");
            if s.discount[i] == 0.0 {
                assert_eq!(y[i], s.reward[i], "terminal: no bootstrap");
            }
        }
    }
    // Dueling: Q = V + A − mean A, so the mean of Q over actions is V.
    let a = DqnAgent::new(5, 4, &[6], false, true, &mut r);
    let s = sample(3, 5, 4, 0, &mut r);
    let q = q_rows(&a, &a.q, &s.obs, 3);
    let mut c = Cache::default();
    a.q.forward(&s.obs, 3, &mut c);
    for i in 0..3 {
        let mean: f32 = q[i * 4..(i + 1) * 4].iter().sum::<f32>() / 4.0;
        assert!((mean - c.output()[i * 5]).abs() < 1e-5);
    }
}

#[test]
fn dqn_hard_sync_every_c_updates_and_polyak_otherwise() {
    let mut r = rng(3);
    let mut a = DqnAgent::new(5, 3, &[6], false, false, &mut r);
    let s = sample(8, 5, 3, 0, &mut r);
    let start = a.target.clone();
    for u in 1..=5u64 {
        a.update(&s, &params(1e-2, 0.0, 1.0, 3));
        if u < 3 {
            assert_eq!(a.target, start, "update {u}: target frozen between syncs");
            assert_ne!(a.q, a.target);
        } else if u == 3 {
            assert_eq!(a.target, a.q, "update 3: synced");
        } else {
            assert_ne!(a.target, a.q, "update {u}: frozen again");
        }
    }
    // τ < 1: after each update θ⁻ ← τθ + (1 − τ)θ⁻.
    let mut b = DqnAgent::new(5, 3, &[6], false, false, &mut r);
    let before = b.target.clone();
    b.update(&s, &params(1e-2, 0.0, 0.1, 3));
    let w = |m: &Mlp| m.layers[0].w[2];
    let want = 0.1 * w(&b.q) + 0.9 * w(&before);
    assert!((w(&b.target) - want).abs() < 1e-6);
    // The TD loss falls when one minibatch is fitted repeatedly (targets from the frozen net).
    let mut c = DqnAgent::new(5, 3, &[16], false, false, &mut r);
    let y = c.targets(&s);
    let l0 = c.loss(&s, &y, 1.0);
    for _ in 0..200 {
        c.update(&s, &params(1e-2, 0.0, 1.0, 1_000_000));
    }
    assert!(
        c.loss(&s, &y, 1.0) < 0.1 * l0,
        "{l0} → {}",
        c.loss(&s, &y, 1.0)
    );
}

#[test]
fn pdqn_and_mpdqn_loss_gradients_match_finite_differences() {
    let slots = vec![vec![0, 1], vec![2], vec![3, 4]];
    for multipass in [false, true] {
        let mut r = rng(4);
        let a = PdqnAgent::new(6, slots.clone(), &[8, 7], multipass, &mut r);
        let s = sample(9, 6, 3, 5, &mut r);
        let y = a.targets(&s);
        for kappa in [1.0f32, 0.0] {
            fd_check(
                &a,
                |a: &mut PdqnAgent| &mut a.q,
                |a, g| {
                    a.q_loss_grads(&s, &y, kappa, g);
                },
                |a| a.q_loss(&s, &y, kappa),
                &format!("Q loss multipass={multipass} kappa={kappa}"),
            );
        }
        // The parameter loss −(1/n) Σ_i Σ_k Q(s_i, k, x(s_i)) through the Q network's input
        // gradient (without inverting gradients, the exact gradient).
        fd_check(
            &a,
            |a: &mut PdqnAgent| &mut a.x,
            |a, g| {
                a.actor_loss_grads(&s.obs, s.n, false, g);
            },
            |a| a.actor_loss(&s.obs, s.n),
            &format!("parameter loss multipass={multipass}"),
        );
    }
}

#[test]
fn mpdqn_value_of_an_action_ignores_the_other_actions_parameters() {
    let slots = vec![vec![0, 1], vec![2], vec![3, 4]];
    let mut r = rng(5);
    for multipass in [true, false] {
        let a = PdqnAgent::new(4, slots.clone(), &[8], multipass, &mut r);
        // Q(s, KICK, ·) via a one-row sample whose stored action is KICK (k = 2).
        let mut s = sample(1, 4, 3, 5, &mut r);
        s.act_d = vec![2];
        let y = [0.0f32];
        let base = a.q_loss(&s, &y, 0.0);
        s.act_c[0] += 0.7; // a DASH parameter
        let moved = a.q_loss(&s, &y, 0.0);
        if multipass {
            assert_eq!(
                base, moved,
                "MP-DQN: Q(s, KICK) must not see DASH's parameters"
            );
        } else {
            assert_ne!(base, moved, "P-DQN's single pass does see them");
        }
    }
}

#[test]
fn pdqn_targets_use_the_target_networks_and_polyak_moves_both() {
    let slots = vec![vec![0, 1], vec![2], vec![3, 4]];
    let mut r = rng(6);
    let mut a = PdqnAgent::new(4, slots, &[8], true, &mut r);
    let s = sample(5, 4, 3, 5, &mut r);
    let y0 = a.targets(&s);
    // Changing the online networks leaves the targets' values alone.
    a.q = Mlp::new(&[9, 8, 3], 1.0, &mut r);
    a.x = Mlp::new(&[4, 8, 5], 1.0, &mut r);
    assert_eq!(a.targets(&s), y0);
    let (q0, x0) = (a.q_target.clone(), a.x_target.clone());
    a.update(&s, &params(1e-3, 1e-4, 0.25, 1));
    let w = |m: &Mlp| m.layers[1].w[0];
    assert!((w(&a.q_target) - (0.25 * w(&a.q) + 0.75 * w(&q0))).abs() < 1e-6);
    assert!((w(&a.x_target) - (0.25 * w(&a.x) + 0.75 * w(&x0))).abs() < 1e-6);
    // A terminal row's target is its reward.
    for i in 0..s.n {
        if s.discount[i] == 0.0 {
            assert_eq!(a.targets(&s)[i], s.reward[i]);
        }
    }
}

#[test]
fn inverting_gradients_scale_by_the_room_left() {
    let mut g = [1.0f32, 1.0, -1.0, -1.0, 2.0, 0.5];
    let p = [0.0f32, 0.8, 0.0, -0.8, 1.5, -1.0];
    invert_gradients(&mut g, &p, -1.0, 1.0);
    // up: (1 − p)/2; down: (p + 1)/2; past the top bound the push reverses.
    let want = [0.5f32, 0.1, -0.5, -0.1, 2.0 * -0.25, 0.5];
    for i in 0..6 {
        assert!(
            (g[i] - want[i]).abs() < 1e-6,
            "{i}: {} vs {}",
            g[i],
            want[i]
        );
    }
}

#[test]
fn high_level_action_table_lists_hfo_offense_actions() {
    let t = TaskConfig::preset("empty-goal").unwrap();
    let (a, n) = high_level_actions(&t, 11);
    assert_eq!(n, vec!["MOVE", "SHOOT", "DRIBBLE", "NOOP"]);
    assert_eq!(a.len(), 4);
    let mut t2 = t.clone();
    t2.offense_npcs = 2;
    let (_, n) = high_level_actions(&t2, 11);
    assert_eq!(&n[4..], ["PASS(7)", "PASS(8)"]);
}

fn tiny(algo: Algo, steps: u64) -> Config {
    let mut c = Config::off_policy(algo);
    c.total_steps = steps;
    c.hidden = vec![32, 32];
    c.num_envs = 2;
    c.off.learning_starts = 500;
    c.off.eps_steps = 1_000;
    c.off.batch_size = 16;
    c.off.buffer_size = 2_000;
    c.off.log_every = 400;
    c.off.saliency_states = 50;
    c.eval_every = 800;
    c.periodic_eval_episodes = 2;
    c.off.n_step = 2;
    c
}

fn strip(m: &[Metrics]) -> Vec<Metrics> {
    m.iter()
        .map(|m| Metrics {
            secs: 0.0,
            learn_secs: 0.0,
            eval_secs: 0.0,
            steps_per_sec: 0.0,
            ..m.clone()
        })
        .collect()
}

#[test]
fn off_policy_smoke_runs_are_bit_reproducible_and_checkpoints_play_back() {
    for algo in [Algo::D3qn, Algo::MpDqn, Algo::Dqn, Algo::PDqn] {
        let run = |dir: &std::path::Path| {
            let t = OffTrainer::new(tiny(algo, 1_600), TaskConfig::preset("empty-goal").unwrap())
                .unwrap();
            let mut rows = Vec::new();
            let s = train_off(t, dir, |m| {
                rows.push(m.clone());
                true
            })
            .unwrap();
            (s, rows)
        };
        let tmp = tempfile::tempdir().unwrap();
        let (s1, m1) = run(&tmp.path().join("a"));
        let (s2, m2) = run(&tmp.path().join("b"));
        assert_eq!(strip(&m1), strip(&m2), "{algo:?}");
        assert_eq!(s1.checkpoint.agent, s2.checkpoint.agent, "{algo:?}");
        assert_eq!(m1.len(), 4, "{algo:?}: one row per 400 env steps");
        assert!(
            m1.iter()
                .all(|m| m.value_loss.is_finite() && m.q_mean.is_finite())
        );
        assert_eq!(m1[0].epsilon, 1.0, "warm-up row");
        assert!(m1.last().unwrap().update > 0, "{algo:?} updated");
        let evals: Vec<&Metrics> = m1.iter().filter(|m| m.eval_max_q.is_some()).collect();
        assert_eq!(
            evals.len(),
            2,
            "{algo:?}: evaluations at 800 and 1,600 steps"
        );
        assert!(
            evals
                .iter()
                .all(|m| m.eval_disc_return.is_some() && m.eval_greedy_success.is_some())
        );
        let dir = tmp.path().join("a");
        assert_files(&dir, &RUN_FILES, algo.name());
        assert_files(&dir, &["saliency.csv"], algo.name());
        let sal = std::fs::read_to_string(dir.join("saliency.csv")).unwrap();
        assert_eq!(
            sal.lines().count(),
            1 + 59,
            "{algo:?}: header + one row per feature"
        );
        let csv = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
        let cols = csv.lines().next().unwrap().split(',').count();
        assert!(csv.lines().all(|l| l.split(',').count() == cols));
        // The checkpoint reloads through `Saved` and acts as the trained agent does.
        let back = Saved::load(&dir.join("latest.json")).unwrap();
        let Saved::OffPolicy(ck) = &back else {
            panic!("{algo:?}: read as a PPO checkpoint")
        };
        assert_eq!(ck.agent, s1.checkpoint.agent);
        let mut env = Env::new(back.task().clone()).unwrap();
        let (obs, _) = env.reset(Some(5)).unwrap();
        let obs = obs.to_vec();
        let input = PolicyInput::for_agent(&env, 0, &obs).unwrap();
        let mut p1 = back.policy(true);
        let mut p2 = Saved::OffPolicy(s1.checkpoint.clone()).policy(true);
        let mut r = rng(9);
        assert_eq!(p1.act(&input, &mut r), p2.act(&input, &mut r));
        let e = back.evaluate_on(back.task(), 3, 1, true, |_| {}).unwrap();
        assert_eq!(e.episodes, 3);
        // Resuming continues the step count.
        let mut more = ck.clone();
        more.config.total_steps = 2_000;
        let mut t = OffTrainer::resume(more).unwrap();
        let m = t.iterate().unwrap();
        assert!(m.steps > 1_600);
    }
}

#[test]
fn off_policy_config_errors_are_clear() {
    let task = TaskConfig::preset("empty-goal").unwrap();
    let mut c = tiny(Algo::D3qn, 100);
    c.off.action_space = halffield::learn::ActionSpace::Low;
    let e = OffTrainer::new(c, task.clone()).err().unwrap().to_string();
    assert!(e.contains("cannot act"), "{e}");
    let mut c = tiny(Algo::MpDqn, 100);
    c.off.batch_size = 0;
    let e = OffTrainer::new(c, task.clone()).err().unwrap().to_string();
    assert!(e.contains("batch_size"), "{e}");
    let c = tiny(Algo::Sac, 100);
    let e = OffTrainer::new(c, task.clone()).err().unwrap().to_string();
    assert!(e.contains("not implemented"), "{e}");
    let e = halffield::learn::train::Trainer::new(tiny(Algo::Dqn, 100), task)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("off-policy"), "{e}");
}

#[test]
fn cli_trains_an_off_policy_learner_and_eval_plays_its_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let config = "num_envs = 2\nhidden = [16]\neval_episodes = 3\neval_greedy = true\n\
         report_heatmap_episodes = 0\nreport_video_episodes = 0\n\
         [off]\nlearning_starts = 200\nbatch_size = 8\nlog_every = 200\n";
    let out = train_cli(tmp.path(), config, &["--algo", "mp-dqn", "--steps", "600"]);
    let report = ["eval.json", "eval-greedy.json", "report.md", "saliency.csv"];
    assert_files(&out, &report, "mp-dqn");
    // The `[off]` table overrode only its own keys: the preset's action space stayed.
    let c: Config =
        toml::from_str(&std::fs::read_to_string(out.join("config.toml")).unwrap()).unwrap();
    assert_eq!(c.off.batch_size, 8);
    assert_eq!(c.off.action_space, halffield::learn::ActionSpace::Low);
    assert_eq!(c.off.buffer_size, 100_000);
    let r = eval_checkpoint_json(&out.join("latest.json"), 2, true);
    assert_eq!(r["episodes"], 2);
    // A bad action space is a clear error, not a panic.
    let o = cli()
        .args([
            "train",
            "--algo",
            "dqn",
            "--action-space",
            "sideways",
            "--out",
        ])
        .arg(tmp.path().join("bad"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown action space"));
}
