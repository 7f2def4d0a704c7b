//! Short training runs: finite losses, rising return, bit-reproducibility, checkpoint reload.
#![cfg(feature = "learn")]

use halffield::agents::{Policy, PolicyInput};
use halffield::hfo::{Env, TaskConfig};
use halffield::learn::agent::LearnedPolicy;
use halffield::learn::checkpoint::Checkpoint;
use halffield::learn::train::{Metrics, RowTrainer, Trainer};
use halffield::learn::{Algo, Config};
use halffield::seed::{Seed, Stream};

fn small(algo: Algo, steps: u64) -> Config {
    Config {
        algo,
        total_steps: steps,
        num_envs: 8,
        horizon: 64,
        minibatch: 128,
        hidden: vec![64, 64],
        lr: 1e-3,
        ..Config::default()
    }
}

fn run(cfg: Config, task: &str) -> (Trainer, Vec<Metrics>) {
    let mut t = Trainer::new(cfg, TaskConfig::preset(task).unwrap()).unwrap();
    let mut ms = Vec::new();
    while !t.done() {
        ms.push(t.iterate().unwrap());
    }
    (t, ms)
}

fn finite(m: &Metrics) -> bool {
    [
        m.policy_loss,
        m.value_loss,
        m.qd_loss,
        m.entropy,
        m.approx_kl,
        m.grad_norm,
    ]
    .iter()
    .all(|v| v.is_finite())
}

#[test]
fn go_to_ball_smoke_run_has_finite_losses_and_rising_return() {
    // ~25k steps of HA-PPO on go-to-ball (a few seconds in release).
    let (_, ms) = run(small(Algo::HaPpo, 24_576), "go-to-ball");
    assert!(ms.iter().all(finite));
    let k = ms.len() / 4;
    let early: f64 = ms[..k].iter().map(|m| m.ep_return).sum::<f64>() / k as f64;
    let late: f64 = ms[ms.len() - k..].iter().map(|m| m.ep_return).sum::<f64>() / k as f64;
    assert!(
        late > early,
        "return did not rise: early {early} late {late}"
    );
}

#[test]
fn every_algorithm_runs_and_is_bit_reproducible() {
    for algo in [Algo::Ppo, Algo::HPpo, Algo::Pappo, Algo::HaPpo] {
        let (a, ma) = run(small(algo, 1024), "empty-goal");
        let (b, mb) = run(small(algo, 1024), "empty-goal");
        assert!(ma.iter().all(finite), "{algo:?}");
        let strip = |m: &[Metrics]| -> Vec<Metrics> {
            m.iter()
                .map(|m| Metrics {
                    secs: 0.0,
                    rollout_secs: 0.0,
                    learn_secs: 0.0,
                    shard_secs: 0.0,
                    eval_secs: 0.0,
                    steps_per_sec: 0.0,
                    ..m.clone()
                })
                .collect()
        };
        assert_eq!(strip(&ma), strip(&mb), "{algo:?}");
        assert_eq!(a.agent, b.agent, "{algo:?}");
    }
}

/// `threads` changes who computes each gradient shard and how many threads step the envs, never
/// the numbers: two updates of every algorithm with 1, 2 and 3 threads give the same bits.
#[test]
fn every_algorithm_is_bit_identical_for_any_thread_count() {
    for algo in [Algo::Ppo, Algo::HPpo, Algo::Pappo, Algo::HaPpo] {
        let runs: Vec<_> = [1, 2, 3]
            .into_iter()
            .map(|threads| {
                // An odd minibatch (two unequal shards) and a last short one.
                let cfg = Config {
                    threads,
                    minibatch: 97,
                    ..small(algo, 1024)
                };
                run(cfg, "empty-goal").0
            })
            .collect();
        for t in &runs[1..] {
            assert_eq!(t.agent, runs[0].agent, "{algo:?} threads {}", t.cfg.threads);
            assert_eq!(t.state, runs[0].state, "{algo:?} threads {}", t.cfg.threads);
        }
    }
}

/// `bootstrap_timeouts = false` (baselines' ppo2) stores every time-out as a terminal step; the
/// default bootstraps it (GAE's truncated branch). Checked on a task with a short time limit.
#[test]
fn bootstrap_timeouts_off_makes_every_episode_end_terminal() {
    let mut task = TaskConfig::preset("empty-goal").unwrap();
    task.sim.hfo.max_trial_time = 20;
    for boot in [true, false] {
        let cfg = Config {
            bootstrap_timeouts: boot,
            ..small(Algo::HaPpo, 512)
        };
        let mut t = Trainer::new(cfg, task.clone()).unwrap();
        let buf = t.collect_rollout().unwrap();
        let trunc = buf.truncated.iter().filter(|&&x| x).count();
        let term = buf.terminated.iter().filter(|&&x| x).count();
        if boot {
            assert!(trunc > 0, "time-outs must be stored as truncations");
        } else {
            assert_eq!(trunc, 0, "no truncation may be bootstrapped");
            assert!(term > 0);
        }
    }
}

/// `eval_every` fills the `eval_*` columns on the first update at or past each multiple (and only
/// there), and does not touch the training RNG: the trained networks are the same without it.
#[test]
fn periodic_evaluation_is_logged_at_its_multiples_and_leaves_training_unchanged() {
    let base = small(Algo::HaPpo, 4 * 512);
    let with = Config {
        eval_every: 1000,
        periodic_eval_episodes: 5,
        ..base.clone()
    };
    let (a, ma) = run(with, "empty-goal");
    let (b, _) = run(base, "empty-goal");
    assert_eq!(a.agent, b.agent);
    // 512 steps per update: evaluations after updates 2 (1024 ≥ 1000) and 4 (2048 ≥ 2000).
    let evaluated: Vec<u64> = ma
        .iter()
        .filter(|m| m.eval_success.is_some())
        .map(|m| m.update)
        .collect();
    assert_eq!(evaluated, vec![2, 4]);
    for m in &ma {
        assert_eq!(m.eval_success.is_some(), m.eval_greedy_success.is_some());
        if let Some(s) = m.eval_success {
            assert!((0.0..=1.0).contains(&s));
        }
    }
    let row = ma[1].csv();
    assert_eq!(
        row.split(',').count(),
        Metrics::CSV_HEADER.split(',').count()
    );
    assert!(ma[0].csv().contains(",,"), "no evaluation: empty fields");
}

#[test]
fn checkpoint_reloads_and_reproduces_the_same_actions() {
    let (t, _) = run(small(Algo::HaPpo, 1024), "empty-goal");
    let dir = std::env::temp_dir().join(format!("halffield-learn-smoke-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("latest.json");
    let ck = t.checkpoint().unwrap();
    ck.save(&p).unwrap();
    let back = Checkpoint::load(&p).unwrap();
    assert_eq!(back.agent, t.agent);
    // Everything, env snapshots included, reads back equal (float bits too: `PartialEq` on f32).
    assert_eq!(back, ck);
    assert_eq!(back.train.as_ref().map(|s| &s.adam), Some(&t.state.adam));
    for greedy in [false, true] {
        let mut p1 = LearnedPolicy::new(t.agent.clone(), greedy);
        let mut p2 = LearnedPolicy::new(back.agent.clone(), greedy);
        let mut env = Env::new(TaskConfig::preset("empty-goal").unwrap()).unwrap();
        let mut obs = env.reset(Some(9)).unwrap().0.to_vec();
        let (mut r1, mut r2) = (
            Seed(1).stream(Stream::Policy, 0),
            Seed(1).stream(Stream::Policy, 0),
        );
        for _ in 0..200 {
            let input = PolicyInput::for_agent(&env, 0, &obs).unwrap();
            let a1 = p1.act(&input, &mut r1);
            let a2 = p2.act(&input, &mut r2);
            assert_eq!(a1, a2);
            obs = env.step(&[a1]).unwrap().obs.to_vec();
        }
    }
    // A resumed trainer continues from the saved position.
    let r = Trainer::resume(back).unwrap();
    assert_eq!(r.state.steps, t.state.steps);
}

/// In process, on a task with a perceiving goalie: a resume from a mid-run checkpoint (through its
/// JSON bytes) reaches the uninterrupted run's networks bit for bit, and the env snapshots are what
/// makes it so: the same checkpoint without them (fresh episodes, as before format v2) ends with
/// other weights.
#[test]
fn a_resume_is_bit_identical_and_needs_the_env_snapshots() {
    let cfg = Config {
        num_envs: 2,
        horizon: 32,
        minibatch: 32,
        hidden: vec![8],
        ..small(Algo::HaPpo, 640)
    };
    let task = TaskConfig::preset("against-keeper").unwrap();
    let mut whole = Trainer::new(cfg.clone(), task.clone()).unwrap();
    while !whole.done() {
        whole.iterate().unwrap();
    }
    let mut first = Trainer::new(cfg, task).unwrap();
    for _ in 0..4 {
        first.iterate().unwrap();
    }
    let dir = std::env::temp_dir().join(format!("halffield-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("mid.json");
    first.checkpoint().unwrap().save(&p).unwrap();
    let finish = |ck: Checkpoint| {
        let mut t = Trainer::resume(ck).unwrap();
        while !t.done() {
            t.iterate().unwrap();
        }
        t.agent
    };
    assert_eq!(finish(Checkpoint::load(&p).unwrap()), whole.agent);
    let mut stripped = Checkpoint::load(&p).unwrap();
    if let Some(s) = stripped.train.as_mut() {
        s.envs = None;
    }
    assert_ne!(
        finish(stripped),
        whole.agent,
        "the env snapshots changed nothing"
    );
    std::fs::remove_dir_all(&dir).ok();
}
