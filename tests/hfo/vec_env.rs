//! `VecEnv` on worker threads: every output bit-identical for 1, 2 and 3 threads in both step
//! modes (7 envs: blocks of 7, of 4+3, of 3+3+1), errors returned as `Err` with the same state for
//! any thread count, and a clean shutdown when dropped mid-run (also from another thread).
//! `Autoreset::NextStep`: bit for bit a loop of single `Env`s driven by Gymnasium's next-step rule,
//! on any thread count.

use std::sync::mpsc;
use std::time::Duration;

use crate::common::random_action;
use halffield::hfo::ActionError;
use halffield::hfo::{Action, Autoreset, Env, EnvError, StepInfo, StepMode, TaskConfig, VecEnv};
use halffield::seed::{Seed, Stream};

/// The thread counts compared: 1 (no workers) always, 2 and 3 with the `parallel` feature.
fn thread_counts() -> Vec<usize> {
    if cfg!(feature = "parallel") {
        vec![1, 2, 3]
    } else {
        vec![1]
    }
}

/// Everything one step call returns.
#[derive(Debug, PartialEq)]
struct Record {
    result: String,
    obs: Vec<u32>,
    rewards: Vec<u32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    infos: Vec<StepInfo>,
}

fn record(v: &VecEnv, result: &Result<(), EnvError>) -> Record {
    Record {
        result: format!("{result:?}"),
        obs: v.obs().iter().map(|x| x.to_bits()).collect(),
        rewards: v.rewards().iter().map(|x| x.to_bits()).collect(),
        terminated: v.terminated().to_vec(),
        truncated: v.truncated().to_vec(),
        infos: v.infos().to_vec(),
    }
}

/// The bits of every env's match state.
fn state_bits(v: &VecEnv) -> Vec<u64> {
    let mut out = Vec::new();
    for env in v.envs() {
        let s = env.state().expect("reset");
        out.push(s.time);
        out.push(s.ball.pos.x.to_bits());
        out.push(s.ball.pos.y.to_bits());
        out.push(s.ball.vel.x.to_bits());
        for p in &s.players {
            out.extend([
                p.pos.x.to_bits(),
                p.pos.y.to_bits(),
                p.body.to_bits(),
                p.stamina.to_bits(),
            ]);
        }
    }
    out
}

fn assert_same(what: &str, a: &[Record], b: &[Record]) {
    assert_eq!(a.len(), b.len(), "{what}: step counts");
    if let Some(k) = (0..a.len()).find(|&k| a[k] != b[k]) {
        panic!(
            "{what}: first difference at step {k}:\n{:?}\nvs\n{:?}",
            a[k], b[k]
        );
    }
}

/// `steps` random steps of `n` envs of `task` on `threads` threads, with the Agent2D-like scripted
/// players (stateful NPCs: the goalie's ball belief, its no-op counter).
fn run(task: &TaskConfig, n: usize, threads: usize, steps: usize) -> (Vec<Record>, Vec<u64>) {
    let mut v = halffield::hfo::VecEnv::new(task, n, threads).unwrap();
    assert_eq!(v.len(), n);
    let a = v.envs()[0].agent_ids().len();
    v.reset(Some(17)).unwrap();
    let mut r = Seed(5).stream(Stream::Policy, 0);
    let mut recs = Vec::with_capacity(steps);
    for _ in 0..steps {
        let acts: Vec<Action> = (0..n * a).map(|_| random_action(&mut r)).collect();
        let res = v.step(&acts);
        assert!(res.is_ok(), "{res:?}");
        recs.push(record(&v, &res));
    }
    (recs, state_bits(&v))
}

#[test]
fn bit_identical_for_1_2_3_threads_in_both_step_modes() {
    for (task, steps) in [("empty-goal", 3000), ("against-keeper", 1500), ("2v2", 800)] {
        for mode in [StepMode::Hfo, StepMode::Clean] {
            let mut t = TaskConfig::preset(task).unwrap();
            t.step_mode = mode;
            let (base, base_state) = run(&t, 7, 1, steps);
            let ends: usize = base
                .iter()
                .map(|r| {
                    r.terminated
                        .iter()
                        .chain(&r.truncated)
                        .filter(|b| **b)
                        .count()
                })
                .sum();
            assert!(ends >= 7, "{task} {mode:?}: only {ends} episode ends");
            // The autoreset table: every ending step carries the terminal observation.
            for r in &base {
                for (e, info) in r.infos.iter().enumerate() {
                    let ended = r.terminated[e] || r.truncated[e];
                    assert_eq!(info.final_obs.is_some(), ended, "{task} {mode:?}");
                }
            }
            for threads in thread_counts().into_iter().skip(1) {
                let (recs, state) = run(&t, 7, threads, steps);
                assert_same(&format!("{task} {mode:?} {threads} threads"), &base, &recs);
                assert_eq!(
                    base_state, state,
                    "{task} {mode:?} {threads} threads: state"
                );
            }
        }
    }
}

#[test]
fn a_failing_env_is_an_err_and_the_rest_is_thread_count_independent() {
    let t = TaskConfig::preset("empty-goal").unwrap();
    let n = 7;
    let go = |threads: usize| {
        let mut v = VecEnv::new(&t, n, threads).unwrap();
        let mut r = Seed(8).stream(Stream::Policy, 0);
        let mut recs = Vec::new();

        // Before any reset, every env needs one.
        let acts = vec![Action::NoOp; n];
        assert!(matches!(v.step(&acts), Err(EnvError::NeedsReset)));
        // A wrong action count is refused before any env is stepped.
        for bad in [n - 1, n + 1, 0] {
            let res = v.step(&vec![Action::NoOp; bad]);
            assert!(
                matches!(res, Err(EnvError::ActionCount { expected, got }) if expected == n && got == bad),
                "{res:?}"
            );
        }

        v.reset(Some(4)).unwrap();
        for step in 0..400 {
            let mut acts: Vec<Action> = (0..n).map(|_| random_action(&mut r)).collect();
            if step % 50 == 10 {
                // Env 5 (in a worker's block for 2 and 3 threads) and env 1 get non-finite
                // parameters: env 1's error wins, both keep their previous outputs.
                acts[5] = Action::Turn {
                    direction: f64::NEG_INFINITY,
                };
                acts[1] = Action::Dash {
                    power: f64::NAN,
                    direction: 0.0,
                };
            }
            if step % 50 == 30 {
                // Only env 6, the last block's only env for 3 threads.
                acts[6] = Action::Kick {
                    power: 50.0,
                    direction: f64::INFINITY,
                };
            }
            let res = v.step(&acts);
            match step % 50 {
                10 => assert!(
                    matches!(
                        &res,
                        Err(EnvError::Action(ActionError::NonFinite { param, .. })) if *param == "power"
                    ),
                    "{res:?}"
                ),
                30 => assert!(
                    matches!(
                        &res,
                        Err(EnvError::Action(ActionError::NonFinite { param, .. })) if *param == "direction"
                    ),
                    "{res:?}"
                ),
                _ => assert!(res.is_ok(), "{res:?}"),
            }
            recs.push(record(&v, &res));
        }
        (recs, state_bits(&v))
    };
    let (base, base_state) = go(1);
    for threads in thread_counts().into_iter().skip(1) {
        let (recs, state) = go(threads);
        assert_same(&format!("errors, {threads} threads"), &base, &recs);
        assert_eq!(base_state, state, "errors, {threads} threads: state");
    }
}

#[test]
fn dropping_mid_run_shuts_down_cleanly_from_any_thread() {
    let t = TaskConfig::preset("empty-goal").unwrap();
    for threads in thread_counts() {
        for idle_ms in [0u64, 30] {
            let mut v = VecEnv::new(&t, 8, threads).unwrap();
            assert_eq!(v.threads(), threads);
            v.reset(Some(1)).unwrap();
            let acts = vec![Action::NoOp; 8];
            for _ in 0..20 {
                v.step(&acts).unwrap();
            }
            // Moved to another thread mid-run: it steps there (the workers now answer that
            // thread), goes idle (the workers park after their bounded spin), and is dropped.
            let (tx, rx) = mpsc::channel();
            std::thread::spawn(move || {
                for _ in 0..20 {
                    v.step(&acts).unwrap();
                }
                std::thread::sleep(Duration::from_millis(idle_ms));
                drop(v);
                tx.send(()).unwrap();
            });
            rx.recv_timeout(Duration::from_secs(60))
                .expect("VecEnv drop hung");
        }
    }
}

#[test]
fn handoffs_survive_tiny_steps_pauses_and_take_backs() {
    // One env per thread, so each step is a few µs; with 8 threads on a small machine most
    // workers are descheduled at any time, so the caller often finishes its block before a worker
    // has claimed its job and steps that job itself; the pauses let the workers park. Every path
    // of the handoff is taken many times: it must not hang and must not change a bit.
    let go = |envs: usize, threads: usize| {
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let t = TaskConfig::preset("empty-goal").unwrap();
            let mut v = VecEnv::new(&t, envs, threads).unwrap();
            v.reset(Some(9)).unwrap();
            let mut r = Seed(2).stream(Stream::Policy, 0);
            let mut h: u64 = 0xcbf2_9ce4_8422_2325;
            for step in 0..12_000u32 {
                let acts: Vec<Action> = (0..envs).map(|_| random_action(&mut r)).collect();
                v.step(&acts).unwrap();
                for x in v.obs().iter().chain(v.rewards()) {
                    h = (h ^ x.to_bits() as u64).wrapping_mul(0x0000_0100_0000_01b3);
                }
                if step % 997 == 0 {
                    std::thread::sleep(Duration::from_micros(200 + (step % 5) as u64 * 300));
                }
            }
            tx.send(h).unwrap();
        });
        rx.recv_timeout(Duration::from_secs(300))
            .unwrap_or_else(|_| panic!("{envs} envs, {threads} threads: a step hung"))
    };
    for envs in [3, 8] {
        let base = go(envs, 1);
        if cfg!(feature = "parallel") {
            for threads in [2, 3, 8] {
                assert_eq!(go(envs, threads), base, "{envs} envs, {threads} threads");
            }
        }
    }
}

/// One step of a loop of single envs under Gymnasium 1.x's next-step rule (the reference the
/// `NextStep` `VecEnv` must equal): a pending env is reset (`reset(None)`) and returns that
/// observation with rewards 0 and flags false; otherwise it steps and returns the terminal
/// observation of an ending step (`final_obs` in `hfo` step mode).
fn next_step_reference(
    envs: &mut [Env],
    pending: &mut [bool],
    acts: &[Action],
    a: usize,
) -> Record {
    let mut rec = Record {
        result: "Ok(())".into(),
        obs: Vec::new(),
        rewards: Vec::new(),
        terminated: Vec::new(),
        truncated: Vec::new(),
        infos: Vec::new(),
    };
    for (i, env) in envs.iter_mut().enumerate() {
        let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        if pending[i] {
            pending[i] = false;
            let (o, info) = env.reset(None).unwrap();
            rec.obs.extend(bits(o));
            rec.rewards.extend(std::iter::repeat_n(0f32.to_bits(), a));
            rec.terminated.push(false);
            rec.truncated.push(false);
            rec.infos.push(info.clone());
        } else {
            let s = env.step(&acts[i * a..(i + 1) * a]).unwrap();
            rec.obs
                .extend(bits(s.info.final_obs.as_deref().unwrap_or(s.obs)));
            rec.rewards.extend(bits(s.rewards));
            rec.terminated.push(s.terminated);
            rec.truncated.push(s.truncated);
            rec.infos.push(s.info.clone());
            pending[i] = s.terminated || s.truncated;
        }
    }
    rec
}

#[test]
fn next_step_autoreset_is_a_loop_of_single_envs_bit_for_bit_on_any_thread_count() {
    let n = 7;
    for (task, steps) in [("empty-goal", 1500), ("against-keeper", 800)] {
        for mode in [StepMode::Hfo, StepMode::Clean] {
            let mut t = TaskConfig::preset(task).unwrap();
            t.step_mode = mode;
            let a = 1;
            // The reference: 7 single envs seeded as `VecEnv::reset(Some(17))` seeds them.
            let mut envs: Vec<Env> = (0..n).map(|_| Env::new(t.clone()).unwrap()).collect();
            for (i, e) in envs.iter_mut().enumerate() {
                e.reset(Some(Seed(17).child(Stream::Env, i as u64).0))
                    .unwrap();
            }
            let mut pending = vec![false; n];
            let mut r = Seed(5).stream(Stream::Policy, 0);
            let acts: Vec<Vec<Action>> = (0..steps)
                .map(|_| (0..n * a).map(|_| random_action(&mut r)).collect())
                .collect();
            let reference: Vec<Record> = acts
                .iter()
                .map(|ac| next_step_reference(&mut envs, &mut pending, ac, a))
                .collect();
            let (mut ends, mut resets) = (0, 0);
            for w in reference.windows(2) {
                for i in 0..n {
                    if w[0].terminated[i] || w[0].truncated[i] {
                        ends += 1;
                        // The reset step: flags false, reward 0, a fresh episode's info.
                        assert!(!w[1].terminated[i] && !w[1].truncated[i]);
                        assert_eq!(w[1].rewards[i], 0f32.to_bits());
                        assert_eq!(w[1].infos[i].episode_steps, 0);
                        resets += 1;
                    }
                }
            }
            assert!(
                ends >= n && resets >= n,
                "{task} {mode:?}: {ends} episode ends"
            );
            for threads in thread_counts() {
                let mut v = VecEnv::new(&t, n, threads)
                    .unwrap()
                    .with_autoreset(Autoreset::NextStep);
                assert_eq!(v.autoreset(), Autoreset::NextStep);
                v.reset(Some(17)).unwrap();
                for (k, ac) in acts.iter().enumerate() {
                    let res = v.step(ac);
                    let rec = record(&v, &res);
                    assert_eq!(
                        rec, reference[k],
                        "{task} {mode:?} {threads} threads: step {k}"
                    );
                    let ended: Vec<bool> = (0..n)
                        .map(|i| v.terminated()[i] || v.truncated()[i])
                        .collect();
                    assert_eq!(v.pending(), &ended[..]);
                }
                // A reset clears the pending resets: the next step steps every env.
                v.reset(Some(17)).unwrap();
                assert!(v.pending().iter().all(|&p| !p));
            }
        }
    }
}

#[test]
fn same_step_is_the_default_and_set_autoreset_switches_back() {
    let t = TaskConfig::preset("empty-goal").unwrap();
    let mut v = VecEnv::new(&t, 2, 1).unwrap();
    assert_eq!(v.autoreset(), Autoreset::SameStep);
    v.set_autoreset(Autoreset::NextStep);
    v.reset(Some(3)).unwrap();
    let acts = vec![Action::NoOp; 2];
    while !v.pending().iter().any(|&p| p) {
        v.step(&acts).unwrap();
    }
    // Switching modes drops the pending resets; same-step never leaves one.
    v.set_autoreset(Autoreset::SameStep);
    assert!(v.pending().iter().all(|&p| !p));
    for _ in 0..300 {
        v.step(&acts).unwrap();
        assert!(v.pending().iter().all(|&p| !p));
    }
}
