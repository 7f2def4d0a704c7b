//! [`VecEnv`]: N environments stepped together, with a documented autoreset.
//!
//! # How it works
//! 1. Env `i` is seeded with `Seed(root).child(Stream::Env, i)`: per-env streams that never overlap.
//! 2. The envs are split into contiguous blocks of `ceil(n / threads)`. `step(actions)` steps every
//!    env and writes observations, rewards and flags into flat buffers laid out
//!    `[env][agent][feature]`. Block 0 is stepped by the calling thread. With the `parallel`
//!    feature every other block has its own persistent worker thread (the `pool` module), which
//!    builds, resets and steps the block's envs in place (so their heap data is that thread's and
//!    shares no cache line with another block's) and writes the block's part of the flat buffers
//!    directly; `step` and `reset` return once every block is done. A block whose worker has not picked it up by the
//!    time the calling thread is done with block 0 (a descheduled or sleeping worker) is stepped by
//!    the calling thread instead, so a busy machine costs at most the single-threaded time. Each
//!    env is independent and always stepped by the same code in the same order, so results are
//!    bit-identical for any thread count.
//! 3. Autoreset, [`Autoreset::SameStep`] (the default, like SB3's VecEnv; what the learner uses):
//!
//! | step mode | the step that ends an episode returns | the next step |
//! |---|---|---|
//! | `hfo` | `terminated`/`truncated` set, obs = the next episode's first observation (HFO already reset), `info.final_obs` = the terminal observation | continues the new episode |
//! | `clean` | `terminated`/`truncated` set, obs = the new episode's first observation after an automatic `reset(None)`; `info.final_obs` = the terminal observation | continues the new episode |
//!
//!    [`Autoreset::NextStep`] (Gymnasium 1.x's `AutoresetMode.NEXT_STEP`, the default of its
//!    vector envs, `gymnasium/vector/sync_vector_env.py` `step`): the step that ends env `i`'s
//!    episode returns the terminal observation (in `hfo` step mode the env's `info.final_obs`, in
//!    `clean` mode the returned one) with `terminated`/`truncated` set, and marks env `i`
//!    [`pending`](VecEnv::pending). On the next `step` env `i` ignores its actions, runs
//!    `Env::reset(None)` instead (in `hfo` step mode: the episode HFO already began, no cycle is
//!    run) and returns that observation with rewards 0, both flags false and the reset's info.
//!    `infos[i]` is always the env's own [`StepInfo`] of that step or reset. So each env's outputs
//!    are, bit for bit, those of a single [`Env`] driven by that rule (tests/hfo/vec_env.rs). The
//!    pending flags travel with the blocks, so the worker threads honour the mode too.
//!
//! 4. Errors: when an env's step (or its `clean`-mode autoreset) fails, every other env is still
//!    stepped, the failing env's outputs keep their previous values, and `step` returns the error
//!    of the lowest-indexed failing env. So the state after an `Err` does not depend on the thread
//!    count either. A panic inside an env's step or reset (a bug, e.g. in a plugged-in NPC) is
//!    caught around that one env on whichever thread steps it and becomes
//!    [`EnvError::Panicked`] naming the env: no hang, no abort, the other envs' outputs are theirs.
//!    (A panic outside the envs, in the pool itself, would still be resumed on the calling thread
//!    once every block is waited for.)
//! 5. `reset` writes each env's first observation and info and clears its `terminated`,
//!    `truncated` and rewards, so no flag of the previous episode survives a reset.

use crate::hfo::actions::Action;
use crate::hfo::env::{Env, EnvError, EnvSnapshot, StepInfo};
use crate::hfo::npc::NpcFactory;
use crate::hfo::tasks::{StepMode, TaskConfig};
use crate::seed::{Seed, Stream};
use std::sync::Arc;

/// When a [`VecEnv`] resets an env whose episode ended (module docs, item 3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Autoreset {
    /// The ending step already returns the next episode's first observation (terminal one in
    /// `info.final_obs`). SB3's convention and the learner's.
    #[default]
    SameStep,
    /// The ending step returns the terminal observation; the env's next step is its reset
    /// (actions ignored, rewards 0, flags false). Gymnasium 1.x's default.
    NextStep,
}

/// N environments of one task.
pub struct VecEnv {
    envs: Vec<Env>,
    autoreset: Autoreset,
    /// Env `i` ended an episode on the last step and resets on the next (`NextStep` only).
    pending: Vec<bool>,
    obs: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    infos: Vec<StepInfo>,
    obs_per_env: usize,
    agents: usize,
    /// Envs per block: block `b` is envs `b*chunk ..`, stepped by worker `b − 1` for `b ≥ 1`.
    #[cfg_attr(
        not(feature = "parallel"),
        expect(dead_code, reason = "the block size is read by the worker pool only")
    )]
    chunk: usize,
    #[cfg(feature = "parallel")]
    pool: Option<pool::Pool>,
}

impl VecEnv {
    /// As [`VecEnv::new`], with every env's scripted players built by `npcs`.
    pub fn with_npcs(
        task: &TaskConfig,
        n: usize,
        threads: usize,
        npcs: Arc<dyn NpcFactory>,
    ) -> Result<VecEnv, EnvError> {
        let n = n.max(1);
        let make = |count: usize| -> Result<Vec<Env>, EnvError> {
            (0..count)
                .map(|_| Env::with_npcs(task.clone(), Box::new(Arc::clone(&npcs))))
                .collect()
        };
        // Blocks of `chunk` envs: block 0 for the calling thread, one worker for each other block.
        #[cfg(feature = "parallel")]
        let chunk = n.div_ceil(threads.max(1));
        #[cfg(not(feature = "parallel"))]
        let chunk = {
            let _ = threads;
            n
        };
        #[cfg_attr(
            not(feature = "parallel"),
            expect(unused_mut, reason = "only the worker pool mutates it")
        )]
        let mut envs = make(chunk)?;
        let agents = envs[0].agent_ids().len();
        let obs_per_env = envs[0].obs_dim() * agents;
        // Each worker builds (and later resets and steps) its own envs, so that their heap data is
        // its own: envs built on one thread have their small hot allocations interleaved in the
        // allocator's memory, and two threads stepping them would share those cache lines.
        #[cfg(feature = "parallel")]
        let (chunk, pool) = match n.div_ceil(chunk) - 1 {
            0 => (n, None),
            workers => match pool::Pool::new(workers, agents, obs_per_env, task, &npcs, chunk, n) {
                Some((p, blocks)) => {
                    for b in blocks {
                        envs.extend(b?);
                    }
                    (chunk, Some(p))
                }
                // The OS refused a thread: run everything on the calling thread.
                None => {
                    envs.extend(make(n - chunk)?);
                    (n, None)
                }
            },
        };
        debug_assert_eq!(envs.len(), n);
        Ok(VecEnv {
            autoreset: Autoreset::SameStep,
            pending: vec![false; n],
            obs: vec![0.0; n * obs_per_env],
            rewards: vec![0.0; n * agents],
            terminated: vec![false; n],
            truncated: vec![false; n],
            infos: vec![StepInfo::default(); n],
            obs_per_env,
            agents,
            chunk,
            #[cfg(feature = "parallel")]
            pool,
            envs,
        })
    }

    /// This `VecEnv` with autoreset `mode` (see [`VecEnv::set_autoreset`]).
    pub fn with_autoreset(mut self, mode: Autoreset) -> VecEnv {
        self.set_autoreset(mode);
        self
    }

    /// Sets the autoreset mode (module docs, item 3). Clears the pending resets: call it before
    /// the first `reset`, or right after one.
    pub fn set_autoreset(&mut self, mode: Autoreset) {
        self.autoreset = mode;
        self.pending.fill(false);
    }

    /// The autoreset mode.
    pub fn autoreset(&self) -> Autoreset {
        self.autoreset
    }

    /// Per env: its episode ended on the last step, so the next `step` resets it instead of
    /// stepping it (always false in `SameStep` mode).
    pub fn pending(&self) -> &[bool] {
        &self.pending
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false (at least one env).
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The envs.
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// Env `i` (panics if `i >= len()`, like slice indexing).
    pub fn env(&self, i: usize) -> &Env {
        &self.envs[i]
    }

    /// Threads that step the envs: the calling thread plus the workers.
    pub fn threads(&self) -> usize {
        #[cfg(feature = "parallel")]
        if let Some(p) = &self.pool {
            return 1 + p.workers();
        }
        1
    }

    /// Observation values per env (agents × obs_dim).
    pub fn obs_per_env(&self) -> usize {
        self.obs_per_env
    }

    /// Resets every env, as [`Env::reset`] does one: `Some(root)` starts env `i` on a new match
    /// from the `i`-th child seed of `root` (stream `Env`); `None` starts every env's next trial.
    /// (Each block on its own thread, like `step`; every env is reset even if one fails, and the
    /// first failing env's error is returned.) Clears the pending `NextStep` resets of the envs
    /// it reset.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<&[f32], EnvError> {
        self.run(Job::Reset(seed), &[])?;
        Ok(&self.obs)
    }

    /// Steps every env (in `NextStep` mode a [pending](VecEnv::pending) env is reset instead and
    /// its actions are ignored). `actions` holds `agents` actions per env, env-major.
    pub fn step(&mut self, actions: &[Action]) -> Result<(), EnvError> {
        if actions.len() != self.agents * self.envs.len() {
            return Err(EnvError::ActionCount {
                expected: self.agents * self.envs.len(),
                got: actions.len(),
            });
        }
        self.run(Job::Step(self.autoreset), actions)
    }

    /// Runs `job` over every env: the blocks on the worker pool (with `parallel`), or all of
    /// them on the calling thread.
    fn run(&mut self, job: Job, actions: &[Action]) -> Result<(), EnvError> {
        let all = BlockMut {
            first: 0,
            envs: &mut self.envs,
            actions,
            out: Out {
                obs: &mut self.obs,
                rewards: &mut self.rewards,
                infos: &mut self.infos,
                term: &mut self.terminated,
                trunc: &mut self.truncated,
                pending: &mut self.pending,
            },
        };
        #[cfg(feature = "parallel")]
        if let Some(pool) = &mut self.pool {
            return pool.run(all, self.chunk, job);
        }
        all.run(job, self.agents, self.obs_per_env)
            .map_err(|f| f.first)
    }

    /// Every env's [`Env::snapshot`], in env order (for a training checkpoint).
    pub fn snapshot(&self) -> Result<Vec<EnvSnapshot>, EnvError> {
        self.envs.iter().map(Env::snapshot).collect()
    }

    /// Restores every env from `snaps` (one per env, as [`VecEnv::snapshot`] gave them) on the
    /// calling thread, and writes their observations into the flat buffer; flags and rewards are
    /// cleared and infos are fresh, as after `reset`. The next `step` gives bit for bit what the
    /// snapshotted `VecEnv`'s next step gave, for any thread count (the worker threads step the
    /// restored envs in place). On an error (wrong count, or an env's own error) every env needs
    /// a `reset(Some(seed))`. Pending `NextStep` resets are cleared (a snapshot does not hold
    /// them), so in that mode the bit-for-bit claim holds when none was pending.
    pub fn restore(&mut self, snaps: &[EnvSnapshot]) -> Result<&[f32], EnvError> {
        if snaps.len() != self.envs.len() {
            return Err(EnvError::Snapshot(format!(
                "{} env snapshots for {} envs",
                snaps.len(),
                self.envs.len()
            )));
        }
        let ope = self.obs_per_env;
        for (i, (env, snap)) in self.envs.iter_mut().zip(snaps).enumerate() {
            env.restore(snap)?;
            self.obs[i * ope..(i + 1) * ope].copy_from_slice(env.observation());
        }
        self.rewards.iter_mut().for_each(|r| *r = 0.0);
        self.terminated.iter_mut().for_each(|f| *f = false);
        self.truncated.iter_mut().for_each(|f| *f = false);
        self.pending.fill(false);
        for (info, env) in self.infos.iter_mut().zip(&self.envs) {
            info.clone_from(env.info());
        }
        Ok(&self.obs)
    }

    /// Observations `[env][agent][feature]`.
    pub fn obs(&self) -> &[f32] {
        &self.obs
    }

    /// Rewards `[env][agent]`.
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }

    /// Terminated flags per env.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }

    /// Truncated flags per env.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }

    /// Infos per env.
    pub fn infos(&self) -> &[StepInfo] {
        &self.infos
    }
}

/// Where a block's step writes: its part of the flat buffers.
struct Out<'a> {
    obs: &'a mut [f32],
    rewards: &'a mut [f32],
    infos: &'a mut [StepInfo],
    term: &'a mut [bool],
    trunc: &'a mut [bool],
    /// The envs' pending `NextStep` resets.
    pending: &'a mut [bool],
}

/// A contiguous block of envs with its actions and its part of the flat buffers.
struct BlockMut<'a> {
    /// Index of the block's first env in the `VecEnv`.
    first: usize,
    envs: &'a mut [Env],
    actions: &'a [Action],
    out: Out<'a>,
}

/// The envs of a block whose step failed.
struct Failed {
    /// The error of the first failing env.
    first: EnvError,
}

/// What a block is asked to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Job {
    /// `step` of every env, with that autoreset.
    Step(Autoreset),
    /// `reset` of every env: `Some(root)` from the root seed's per-env seeds, `None` the next trial.
    Reset(Option<u64>),
}

impl BlockMut<'_> {
    fn run(self, job: Job, a: usize, ope: usize) -> Result<(), Failed> {
        match job {
            Job::Step(mode) => self.step(a, ope, mode),
            Job::Reset(seed) => self.reset(seed, ope),
        }
    }

    /// Resets every env (from `root`'s per-env seeds, or to its next trial), even after a failure.
    fn reset(mut self, root: Option<u64>, ope: usize) -> Result<(), Failed> {
        let root = root.map(Seed);
        let mut failed: Option<Failed> = None;
        let a = self.out.rewards.len() / self.envs.len().max(1);
        for (k, env) in self.envs.iter_mut().enumerate() {
            let i = (self.first + k) as u64;
            let out = &mut self.out;
            let r = catch_env(self.first + k, || {
                let (obs, info) = env.reset(root.map(|r| r.child(Stream::Env, i).0))?;
                out.obs[k * ope..(k + 1) * ope].copy_from_slice(obs);
                out.infos[k].clone_from(info);
                out.term[k] = false;
                out.trunc[k] = false;
                out.rewards[k * a..(k + 1) * a].fill(0.0);
                out.pending[k] = false;
                Ok(())
            });
            match r {
                Ok(()) => {}
                Err(e) => {
                    if failed.is_none() {
                        failed = Some(Failed { first: e });
                    }
                }
            }
        }
        failed.map_or(Ok(()), Err)
    }

    /// Steps every env of the block in order, even after a failure; `a` agents per env, `ope`
    /// observation values per env, autoreset `mode`. A failing env's outputs (and its pending
    /// flag) are left as they were.
    ///
    /// The flags and rewards are a few bytes per env, so a block's share of them sits in the same
    /// cache lines as its neighbours' shares (a 64-byte line holds 64 flags): they are staged per
    /// group of envs and written in one burst, so that those lines cross between the cores once
    /// per group, not once per env.
    fn step(self, a: usize, ope: usize, mode: Autoreset) -> Result<(), Failed> {
        const GROUP: usize = 64;
        const STAGE: usize = 256;
        let g = (STAGE / a.max(1)).clamp(1, GROUP);
        let mut stage = [0f32; STAGE];
        let mut heap = Vec::new();
        let rew: &mut [f32] = if g * a <= STAGE {
            &mut stage
        } else {
            heap.resize(g * a, 0.0);
            &mut heap
        };
        let mut flags = [(false, false); GROUP];
        let mut ok = [false; GROUP];
        let out = self.out;
        let mut failed: Option<Failed> = None;
        for (c, envs) in self.envs.chunks_mut(g).enumerate() {
            let k0 = c * g;
            for (j, env) in envs.iter_mut().enumerate() {
                let k = k0 + j;
                let pending = &mut out.pending[k];
                let r = catch_env(self.first + k, || {
                    let actions = &self.actions[k * a..(k + 1) * a];
                    let slots = EnvOut {
                        obs: &mut out.obs[k * ope..(k + 1) * ope],
                        rewards: &mut rew[j * a..(j + 1) * a],
                        info: &mut out.infos[k],
                    };
                    match mode {
                        Autoreset::SameStep => step_one(env, actions, slots),
                        Autoreset::NextStep => step_next(env, actions, slots, pending),
                    }
                });
                ok[j] = r.is_ok();
                match r {
                    Ok(f) => flags[j] = f,
                    Err(e) => {
                        if failed.is_none() {
                            failed = Some(Failed { first: e });
                        }
                    }
                }
            }
            for j in (0..envs.len()).filter(|&j| ok[j]) {
                let k = k0 + j;
                (out.term[k], out.trunc[k]) = flags[j];
                out.rewards[k * a..(k + 1) * a].copy_from_slice(&rew[j * a..(j + 1) * a]);
            }
        }
        failed.map_or(Ok(()), Err)
    }
}

/// Runs `f` (one env's step or reset) and turns a panic inside it into [`EnvError::Panicked`]
/// for env `env`. `f` only touches that env and its own slots of the outputs (written once
/// nothing can fail), so unwinding out of it leaves no other env's data half-written.
fn catch_env<T>(env: usize, f: impl FnOnce() -> Result<T, EnvError>) -> Result<T, EnvError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|p| {
        let message = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "(non-string panic payload)".into());
        Err(EnvError::Panicked { env, message })
    })
}

/// One env's slots of a step's outputs: its observation, its agents' rewards (staged) and its info.
struct EnvOut<'a> {
    obs: &'a mut [f32],
    rewards: &'a mut [f32],
    info: &'a mut StepInfo,
}

impl EnvOut<'_> {
    /// Copies a step's outputs into the slots.
    fn write(self, obs: &[f32], rewards: &[f32], info: &StepInfo) {
        self.obs.copy_from_slice(obs);
        self.rewards.copy_from_slice(rewards);
        self.info.clone_from(info);
    }
}

/// One env's step with the `clean`-mode autoreset. Writes the outputs only once nothing can fail
/// any more, so a failing env's outputs stay as they were. Returns (terminated, truncated).
fn step_one(env: &mut Env, actions: &[Action], out: EnvOut<'_>) -> Result<(bool, bool), EnvError> {
    let clean = env.task().step_mode == StepMode::Clean;
    let s = env.step(actions)?;
    let (term, trunc) = (s.terminated, s.truncated);
    if clean && (term || trunc) {
        // Rare (once an episode): keep the terminal step's outputs while the env resets.
        let final_obs = s.obs.to_vec();
        let terminal_rewards = s.rewards.to_vec();
        let mut terminal_info = s.info.clone();
        let (o, _) = env.reset(None)?;
        out.obs.copy_from_slice(o);
        out.rewards.copy_from_slice(&terminal_rewards);
        terminal_info.final_obs = Some(final_obs);
        *out.info = terminal_info;
    } else {
        out.write(s.obs, s.rewards, s.info);
    }
    Ok((term, trunc))
}

/// One env's step in `NextStep` mode: its reset if `pending`, else its step with the terminal
/// observation returned as is. Writes the outputs (and `pending`) only once nothing can fail.
fn step_next(
    env: &mut Env,
    actions: &[Action],
    out: EnvOut<'_>,
    pending: &mut bool,
) -> Result<(bool, bool), EnvError> {
    if *pending {
        let (o, i) = env.reset(None)?;
        out.obs.copy_from_slice(o);
        out.rewards.fill(0.0);
        out.info.clone_from(i);
        *pending = false;
        return Ok((false, false));
    }
    let s = env.step(actions)?;
    let (term, trunc) = (s.terminated, s.truncated);
    // In `hfo` step mode the returned observation already belongs to the next episode.
    out.write(
        s.info.final_obs.as_deref().unwrap_or(s.obs),
        s.rewards,
        s.info,
    );
    *pending = term || trunc;
    Ok((term, trunc))
}

#[cfg(feature = "parallel")]
mod pool;

#[cfg(all(test, feature = "parallel"))]
mod tests {
    use super::*;
    use crate::hfo::npc::{Npc, NpcFactory, NpcRole};
    use crate::seed::Rng;
    use crate::sim::Command;
    use crate::sim::config::SimConfig;
    use crate::sim::state::MatchState;

    struct PanicNpcs;
    struct PanicNpc;
    impl Npc for PanicNpc {
        fn act(&mut self, _: &MatchState, _: &SimConfig, _: usize, _: &mut Rng) -> Command {
            panic!("test NPC panics on purpose");
        }
    }
    impl NpcFactory for PanicNpcs {
        fn make(&self, _: NpcRole, _: &crate::hfo::TaskConfig) -> Box<dyn Npc> {
            Box::new(PanicNpc)
        }
    }

    fn noops(v: &VecEnv) -> Vec<Action> {
        vec![Action::NoOp; v.len() * v.envs()[0].agent_ids().len()]
    }

    #[test]
    fn drop_joins_the_workers_whether_spinning_or_parked() {
        let t = TaskConfig::preset("empty-goal").unwrap();
        for sleep_ms in [0u64, 20] {
            let mut v = VecEnv::new(&t, 6, 3).unwrap();
            assert_eq!(v.threads(), 3);
            let weak = pool::shared_weak(v.pool.as_ref().unwrap());
            v.reset(Some(1)).unwrap();
            let acts = noops(&v);
            for _ in 0..50 {
                v.step(&acts).unwrap();
            }
            // 0 ms: the workers are still spinning; 20 ms: they have parked.
            std::thread::sleep(std::time::Duration::from_millis(sleep_ms));
            // Each worker holds a clone of the shared state until its thread function returns.
            assert_eq!(weak.strong_count(), 3);
            drop(v);
            assert_eq!(weak.strong_count(), 0, "a worker outlived the VecEnv");
        }
    }

    /// A panic in one env's NPC comes back as `EnvError::Panicked` naming that env, for any
    /// thread count (the env on the calling thread or on a worker), every call; the other envs'
    /// outputs are bit for bit those of the same envs in a `VecEnv` without the faulty env.
    #[test]
    fn a_panic_in_one_env_is_an_error_naming_it_and_the_others_are_untouched() {
        let t = TaskConfig::preset("against-keeper").unwrap();
        for threads in [1, 2, 3] {
            for bad in [0usize, 3] {
                let mut v = VecEnv::new(&t, 4, threads).unwrap();
                let mut good = VecEnv::new(&t, 4, threads).unwrap();
                v.envs[bad] = Env::with_npcs(t.clone(), Box::new(PanicNpcs)).unwrap();
                v.reset(Some(2)).unwrap();
                good.reset(Some(2)).unwrap();
                let acts = noops(&v);
                let ope = v.obs_per_env();
                for _ in 0..3 {
                    match v.step(&acts) {
                        Err(EnvError::Panicked { env, message }) => {
                            assert_eq!(env, bad);
                            assert!(message.contains("on purpose"), "{message}");
                        }
                        other => panic!("expected Panicked, got {other:?}"),
                    }
                    good.step(&acts).unwrap();
                    for i in (0..4).filter(|&i| i != bad) {
                        let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                        assert_eq!(
                            bits(&v.obs()[i * ope..(i + 1) * ope]),
                            bits(&good.obs()[i * ope..(i + 1) * ope]),
                            "threads {threads}, env {i}"
                        );
                        assert_eq!(v.rewards()[i].to_bits(), good.rewards()[i].to_bits());
                        assert_eq!(v.infos()[i], good.infos()[i]);
                    }
                }
                if threads > 1 {
                    let weak = pool::shared_weak(v.pool.as_ref().unwrap());
                    drop(v);
                    assert_eq!(weak.strong_count(), 0);
                }
            }
        }
    }

    /// `reset` clears the flags and rewards of the previous step (found by `halffield fuzz`:
    /// they used to survive it, so a fresh episode could read `terminated`).
    #[test]
    fn reset_clears_the_flags_of_the_previous_episode() {
        let t = TaskConfig::preset("empty-goal").unwrap();
        let mut v = VecEnv::new(&t, 2, 1).unwrap();
        v.reset(Some(1)).unwrap();
        let acts = noops(&v);
        while !v.terminated().iter().chain(v.truncated()).any(|&f| f) {
            v.step(&acts).unwrap();
        }
        v.reset(Some(1)).unwrap();
        assert!(!v.terminated().iter().chain(v.truncated()).any(|&f| f));
        assert!(v.rewards().iter().all(|&r| r == 0.0));
    }
}
