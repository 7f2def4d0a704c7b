//! [`VecEnv`]: N environments stepped together, with a documented autoreset.
//!
//! # How it works
//! 1. Env `i` is seeded with `Seed(root).child(Stream::Env, i)`: per-env streams that never overlap.
//! 2. The envs are split into contiguous blocks of `ceil(n / threads)`. `step(actions)` steps every
//!    env and copies observations, rewards and flags into flat buffers laid out
//!    `[env][agent][feature]`. Block 0 is stepped by the calling thread, straight into the flat
//!    buffers. With the `parallel` feature every other block is stepped by its own persistent
//!    worker thread (the `pool` module): the block (its envs and scratch output buffers) is moved
//!    to the worker for the duration of the step and moved back, and its outputs are copied into
//!    the flat buffers. A block its worker has not picked up by the time the calling thread is done
//!    with block 0 (a descheduled or sleeping worker) is taken back and stepped by the calling
//!    thread, so a busy machine costs at most the single-threaded time. Each env is independent and
//!    always stepped by the same code in the same order, so results are bit-identical for any
//!    thread count.
//! 3. Autoreset (same-step, like SB3's VecEnv):
//!
//! | mode | the step that ends an episode returns | the next step |
//! |---|---|---|
//! | `hfo` | `terminated`/`truncated` set, obs = the next episode's first observation (HFO already reset), `info.final_obs` = the terminal observation | continues the new episode |
//! | `clean` | `terminated`/`truncated` set, obs = the new episode's first observation after an automatic `reset(None)`; `info.final_obs` = the terminal observation | continues the new episode |
//!
//! 4. Errors: when an env's step (or its `clean`-mode autoreset) fails, every other env is still
//!    stepped, the failing env's outputs keep their previous values, and `step` returns the error
//!    of the lowest-indexed failing env. So the state after an `Err` does not depend on the thread
//!    count either. A panic inside an env (a bug) is caught on the worker, every block is collected,
//!    and the panic is then resumed on the calling thread, as it would be with one thread.

use std::panic::{self, AssertUnwindSafe};

use crate::hfo::actions::Action;
use crate::hfo::env::{Env, EnvError, StepInfo};
use crate::hfo::tasks::{StepMode, TaskConfig};
use crate::seed::{Seed, Stream};

/// N environments of one task.
pub struct VecEnv {
    /// The envs in contiguous blocks of `chunk` (the last may be shorter). Block `b ≥ 1` is held by
    /// worker `b − 1` only while `step` runs; between calls every block is here.
    blocks: Vec<Block>,
    chunk: usize,
    n: usize,
    obs: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    infos: Vec<StepInfo>,
    obs_per_env: usize,
    agents: usize,
    #[cfg(feature = "parallel")]
    pool: Option<pool::Pool>,
}

impl VecEnv {
    /// `n` envs of `task`; `threads` threads in all (1 = the calling thread only; more needs the
    /// `parallel` feature and starts `min(threads, n) − 1` worker threads, which live as long as
    /// the `VecEnv`).
    pub fn new(task: &TaskConfig, n: usize, threads: usize) -> Result<VecEnv, EnvError> {
        let mut envs: Vec<Env> = (0..n.max(1))
            .map(|_| Env::new(task.clone()))
            .collect::<Result<_, _>>()?;
        let agents = envs[0].agent_ids().len();
        let obs_per_env = envs[0].obs_dim() * agents;
        let n = envs.len();
        // Blocks of `chunk` envs: block 0 for the calling thread, one worker for each other block.
        #[cfg(feature = "parallel")]
        let (chunk, pool) = {
            let chunk = n.div_ceil(threads.max(1));
            match n.div_ceil(chunk) - 1 {
                0 => (n, None),
                workers => match pool::Pool::new(workers, agents, obs_per_env) {
                    Some(p) => (chunk, Some(p)),
                    // The OS refused a thread: run everything on the calling thread.
                    None => (n, None),
                },
            }
        };
        #[cfg(not(feature = "parallel"))]
        let chunk = {
            let _ = threads;
            n
        };
        let mut blocks = Vec::new();
        while !envs.is_empty() {
            let rest = envs.split_off(chunk.min(envs.len()));
            let block = if blocks.is_empty() {
                // Block 0 writes into the flat buffers directly.
                Block {
                    envs,
                    ..Block::default()
                }
            } else {
                Block::with_buffers(envs, agents, obs_per_env)
            };
            blocks.push(block);
            envs = rest;
        }
        Ok(VecEnv {
            blocks,
            chunk,
            n,
            obs: vec![0.0; n * obs_per_env],
            rewards: vec![0.0; n * agents],
            terminated: vec![false; n],
            truncated: vec![false; n],
            infos: vec![StepInfo::default(); n],
            obs_per_env,
            agents,
            #[cfg(feature = "parallel")]
            pool,
        })
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false (at least one env).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Env `i` (panics if `i >= len()`, like slice indexing).
    pub fn env(&self, i: usize) -> &Env {
        &self.blocks[i / self.chunk].envs[i % self.chunk]
    }

    /// The envs, in index order.
    pub fn envs(&self) -> impl ExactSizeIterator<Item = &Env> + DoubleEndedIterator {
        (0..self.n).map(move |i| self.env(i))
    }

    /// Threads that step the envs (the calling thread plus the workers).
    pub fn threads(&self) -> usize {
        self.blocks.len()
    }

    /// Observation values per env (agents × obs_dim).
    pub fn obs_per_env(&self) -> usize {
        self.obs_per_env
    }

    /// Resets every env from the root seed.
    pub fn reset(&mut self, seed: u64) -> Result<&[f32], EnvError> {
        let root = Seed(seed);
        let ope = self.obs_per_env;
        let mut i = 0usize;
        for block in &mut self.blocks {
            for env in &mut block.envs {
                let (obs, info) = env.reset(Some(root.child(Stream::Env, i as u64).0))?;
                self.obs[i * ope..(i + 1) * ope].copy_from_slice(obs);
                self.infos[i].clone_from(info);
                i += 1;
            }
        }
        Ok(&self.obs)
    }

    /// Steps every env. `actions` holds `agents` actions per env, env-major.
    pub fn step(&mut self, actions: &[Action]) -> Result<(), EnvError> {
        let a = self.agents;
        if actions.len() != a * self.n {
            return Err(EnvError::ActionCount {
                expected: a * self.n,
                got: actions.len(),
            });
        }
        #[cfg(feature = "parallel")]
        self.dispatch(actions);
        // Block 0 on this thread, into the flat buffers.
        let ope = self.obs_per_env;
        let m = self.blocks[0].envs.len();
        let own = panic::catch_unwind(AssertUnwindSafe(|| {
            step_envs(
                &mut self.blocks[0].envs,
                &actions[..m * a],
                Out {
                    obs: &mut self.obs[..m * ope],
                    rewards: &mut self.rewards[..m * a],
                    infos: &mut self.infos[..m],
                    term: &mut self.terminated[..m],
                    trunc: &mut self.truncated[..m],
                },
                a,
                ope,
            )
            .map_err(|f| f.first)
        }));
        #[cfg(feature = "parallel")]
        let own = self.collect(own);
        own.unwrap_or_else(|p| panic::resume_unwind(p))
    }

    /// Hands every block but the first to its worker, with a copy of its actions.
    #[cfg(feature = "parallel")]
    fn dispatch(&mut self, actions: &[Action]) {
        let Some(pool) = &mut self.pool else { return };
        let (a, c) = (self.agents, self.chunk);
        pool.begin();
        for b in 1..self.blocks.len() {
            let mut block = std::mem::take(&mut self.blocks[b]);
            let lo = b * c;
            block.actions.clear();
            block
                .actions
                .extend_from_slice(&actions[lo * a..(lo + block.envs.len()) * a]);
            pool.send(b - 1, block);
        }
    }

    /// Waits for the workers' blocks in block order, puts them back and copies their outputs into
    /// the flat buffers. Returns the first panic, else the first error, of `own` (block 0's result)
    /// and the workers' blocks, in block order, so the lowest failing env's error wins.
    #[cfg(feature = "parallel")]
    fn collect(
        &mut self,
        own: std::thread::Result<Result<(), EnvError>>,
    ) -> std::thread::Result<Result<(), EnvError>> {
        let Some(pool) = &self.pool else { return own };
        let (a, ope, c) = (self.agents, self.obs_per_env, self.chunk);
        let mut acc = own;
        for b in 1..self.blocks.len() {
            // A block whose worker has not picked it up yet (descheduled, or still waking up) is
            // stepped here instead: never slower than waiting for it.
            let (mut block, outcome) = match pool.reclaim(b - 1) {
                Some(mut block) => {
                    let o = panic::catch_unwind(AssertUnwindSafe(|| block.step_own(a, ope)));
                    (block, o)
                }
                None => pool.recv(b - 1),
            };
            let flat = Out {
                obs: &mut self.obs,
                rewards: &mut self.rewards,
                infos: &mut self.infos,
                term: &mut self.terminated,
                trunc: &mut self.truncated,
            };
            let r = match outcome {
                Ok(Ok(())) => {
                    copy_back(flat, &mut block, b * c, &[], a, ope);
                    Ok(Ok(()))
                }
                Ok(Err(f)) => {
                    copy_back(flat, &mut block, b * c, &f.envs, a, ope);
                    Ok(Err(f.first))
                }
                Err(p) => Err(p),
            };
            self.blocks[b] = block;
            acc = match (acc, r) {
                (Err(p), _) | (Ok(_), Err(p)) => Err(p),
                (Ok(Err(e)), Ok(_)) => Ok(Err(e)),
                (Ok(Ok(())), r) => r,
            };
        }
        acc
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

/// Copies a worker block's outputs into the flat buffers at env `lo`, except those of the envs
/// (block-relative indices, ascending) in `failed`, whose flat outputs keep their values.
#[cfg(feature = "parallel")]
fn copy_back(flat: Out<'_>, block: &mut Block, lo: usize, failed: &[usize], a: usize, ope: usize) {
    let m = block.envs.len();
    let mut copy = |k0: usize, k1: usize| {
        if k0 >= k1 {
            return;
        }
        let (g0, g1) = (lo + k0, lo + k1);
        flat.obs[g0 * ope..g1 * ope].copy_from_slice(&block.obs[k0 * ope..k1 * ope]);
        flat.rewards[g0 * a..g1 * a].copy_from_slice(&block.rewards[k0 * a..k1 * a]);
        flat.term[g0..g1].copy_from_slice(&block.term[k0..k1]);
        flat.trunc[g0..g1].copy_from_slice(&block.trunc[k0..k1]);
        // A swap, not a clone: the block's buffer is scratch that the next step overwrites
        // (reusing the vectors' storage).
        flat.infos[g0..g1].swap_with_slice(&mut block.infos[k0..k1]);
    };
    let mut k0 = 0;
    for &k in failed {
        copy(k0, k);
        k0 = k + 1;
    }
    copy(k0, m);
}

/// A contiguous block of envs. Blocks stepped by a worker also carry a copy of their actions and
/// their own output buffers (scratch, copied into the flat buffers after each step); block 0
/// writes into the flat buffers and leaves these empty.
#[derive(Default)]
#[cfg_attr(not(feature = "parallel"), allow(dead_code))]
struct Block {
    envs: Vec<Env>,
    actions: Vec<Action>,
    obs: Vec<f32>,
    rewards: Vec<f32>,
    infos: Vec<StepInfo>,
    term: Vec<bool>,
    trunc: Vec<bool>,
}

impl Block {
    fn with_buffers(envs: Vec<Env>, a: usize, ope: usize) -> Block {
        let m = envs.len();
        Block {
            actions: Vec::with_capacity(m * a),
            obs: vec![0.0; m * ope],
            rewards: vec![0.0; m * a],
            infos: vec![StepInfo::default(); m],
            term: vec![false; m],
            trunc: vec![false; m],
            envs,
        }
    }

    /// Steps the block into its own buffers (on a worker).
    #[cfg(feature = "parallel")]
    fn step_own(&mut self, a: usize, ope: usize) -> Result<(), Failed> {
        step_envs(
            &mut self.envs,
            &self.actions,
            Out {
                obs: &mut self.obs,
                rewards: &mut self.rewards,
                infos: &mut self.infos,
                term: &mut self.term,
                trunc: &mut self.trunc,
            },
            a,
            ope,
        )
    }
}

/// Where a block's step writes.
struct Out<'a> {
    obs: &'a mut [f32],
    rewards: &'a mut [f32],
    infos: &'a mut [StepInfo],
    term: &'a mut [bool],
    trunc: &'a mut [bool],
}

/// The envs of a block whose step failed.
struct Failed {
    /// The error of the first failing env.
    first: EnvError,
    /// Every failing env, block-relative, ascending.
    #[cfg_attr(not(feature = "parallel"), allow(dead_code))]
    envs: Vec<usize>,
}

/// Steps every env of a block in order, even after a failure; `a` agents per env, `ope`
/// observation values per env. A failing env's outputs are left as they were.
fn step_envs(
    envs: &mut [Env],
    actions: &[Action],
    out: Out<'_>,
    a: usize,
    ope: usize,
) -> Result<(), Failed> {
    let mut failed: Option<Failed> = None;
    for (k, env) in envs.iter_mut().enumerate() {
        let r = step_one(
            env,
            &actions[k * a..(k + 1) * a],
            &mut out.obs[k * ope..(k + 1) * ope],
            &mut out.rewards[k * a..(k + 1) * a],
            &mut out.infos[k],
        );
        match r {
            Ok((term, trunc)) => {
                out.term[k] = term;
                out.trunc[k] = trunc;
            }
            Err(e) => match &mut failed {
                None => {
                    failed = Some(Failed {
                        first: e,
                        envs: vec![k],
                    })
                }
                Some(f) => f.envs.push(k),
            },
        }
    }
    failed.map_or(Ok(()), Err)
}

/// One env's step with the `clean`-mode autoreset. Writes the outputs only once nothing can fail
/// any more, so a failing env's outputs stay as they were. Returns (terminated, truncated).
fn step_one(
    env: &mut Env,
    actions: &[Action],
    obs: &mut [f32],
    rewards: &mut [f32],
    info: &mut StepInfo,
) -> Result<(bool, bool), EnvError> {
    let clean = env.task().step_mode == StepMode::Clean;
    let s = env.step(actions)?;
    let (term, trunc) = (s.terminated, s.truncated);
    if clean && (term || trunc) {
        // Rare (once an episode): keep the terminal step's outputs while the env resets.
        let final_obs = s.obs.to_vec();
        let terminal_rewards = s.rewards.to_vec();
        let mut terminal_info = s.info.clone();
        let (o, _) = env.reset(None)?;
        obs.copy_from_slice(o);
        rewards.copy_from_slice(&terminal_rewards);
        terminal_info.final_obs = Some(final_obs);
        *info = terminal_info;
    } else {
        obs.copy_from_slice(s.obs);
        rewards.copy_from_slice(s.rewards);
        info.clone_from(s.info);
    }
    Ok((term, trunc))
}

/// Persistent worker threads, one per block but the first.
///
/// Worker `w` owns slot `w`: an epoch counter `go` written by the caller, an epoch counter `done`
/// written by the worker, and a mutex-guarded cell through which the block travels (caller →
/// worker as a job, worker → caller as a result). A step is: the caller puts each job (tagged with
/// the step's epoch) in its slot, sets `go` to the epoch and unparks the worker (an atomic swap
/// when the worker is still spinning, a futex wake only when it sleeps); the worker, spinning on
/// `go` for up to `SPIN` before it parks, takes the job, steps it, puts the result back, sets
/// `done` to the job's epoch and unparks the caller, which spins (then parks) on `done` the same
/// way. Whoever takes a job out of the cell owns it: the caller takes back a job still waiting
/// there once its own block is done, and the worker then finds the cell empty (or already holding
/// the next step's job, which is why it answers with the job's epoch, not the `go` it read). The
/// mutexes are held for a move each and almost never contended. No `unsafe`: the envs move between
/// threads by value.
#[cfg(feature = "parallel")]
mod pool {
    use std::hint::spin_loop;
    use std::panic::{self, AssertUnwindSafe};
    use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
    use std::sync::{Arc, Mutex, MutexGuard};
    use std::thread::{self, JoinHandle, Thread};
    use std::time::{Duration, Instant};

    use super::{Block, Failed};

    /// How long a waiting thread spins before it parks. A step call follows the previous one
    /// within microseconds in a training loop, so a worker is normally still spinning when the next
    /// step starts and wakes in well under a microsecond; parked, it takes a futex wake (~10 µs on
    /// a VM).
    pub(super) const SPIN: Duration = Duration::from_micros(50);

    /// Busy-wait iterations (`spin_loop` hints, tens of ns each) before the waiter starts yielding.
    const BUSY_SPINS: u32 = 256;

    /// A worker's result: the block's step result, or the payload of a panic inside it.
    pub(super) type Outcome = std::thread::Result<Result<(), Failed>>;

    enum Cell {
        Idle,
        /// A block to step for the given epoch, and the thread to unpark when it is done.
        Job(Block, Thread, u64),
        Done(Block, Outcome),
    }

    /// One worker's mailbox, on its own cache lines.
    #[repr(align(128))]
    struct Slot {
        go: AtomicU64,
        done: AtomicU64,
        cell: Mutex<Cell>,
    }

    struct Shared {
        slots: Vec<Slot>,
        shutdown: AtomicBool,
        agents: usize,
        obs_per_env: usize,
    }

    pub(super) struct Pool {
        shared: Arc<Shared>,
        handles: Vec<JoinHandle<()>>,
        epoch: u64,
    }

    fn lock(cell: &Mutex<Cell>) -> MutexGuard<'_, Cell> {
        // Nothing panics while a cell is locked, so a poisoned lock still holds a valid cell.
        cell.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Spins on `ready` (a few µs of busy-waiting, then yielding the core for up to [`SPIN`], so
    /// that a descheduled partner thread can run), then calls `sleep` until `ready`.
    fn wait_until(mut ready: impl FnMut() -> bool, mut sleep: impl FnMut()) {
        for _ in 0..BUSY_SPINS {
            if ready() {
                return;
            }
            spin_loop();
        }
        let t0 = Instant::now();
        while t0.elapsed() < SPIN {
            if ready() {
                return;
            }
            thread::yield_now();
        }
        while !ready() {
            sleep();
        }
    }

    impl Pool {
        /// `workers` threads; `None` if the OS refuses one (those already started are stopped).
        pub(super) fn new(workers: usize, agents: usize, obs_per_env: usize) -> Option<Pool> {
            let shared = Arc::new(Shared {
                slots: (0..workers)
                    .map(|_| Slot {
                        go: AtomicU64::new(0),
                        done: AtomicU64::new(0),
                        cell: Mutex::new(Cell::Idle),
                    })
                    .collect(),
                shutdown: AtomicBool::new(false),
                agents,
                obs_per_env,
            });
            let mut pool = Pool {
                shared,
                handles: Vec::with_capacity(workers),
                epoch: 0,
            };
            for w in 0..workers {
                let shared = Arc::clone(&pool.shared);
                let h = thread::Builder::new()
                    .name(format!("vec-env-{}", w + 1))
                    .spawn(move || run(&shared, w))
                    .ok()?; // dropping `pool` stops the workers started so far
                pool.handles.push(h);
            }
            Some(pool)
        }

        /// Starts a step.
        pub(super) fn begin(&mut self) {
            self.epoch += 1;
        }

        /// Hands `block` to worker `w` for the current step.
        pub(super) fn send(&self, w: usize, block: Block) {
            let slot = &self.shared.slots[w];
            *lock(&slot.cell) = Cell::Job(block, thread::current(), self.epoch);
            slot.go.store(self.epoch, Ordering::Release);
            self.handles[w].thread().unpark();
        }

        /// Takes back the current step's job of worker `w` if the worker has not started it.
        pub(super) fn reclaim(&self, w: usize) -> Option<Block> {
            let mut cell = lock(&self.shared.slots[w].cell);
            match std::mem::replace(&mut *cell, Cell::Idle) {
                Cell::Job(block, _, _) => Some(block),
                other => {
                    *cell = other;
                    None
                }
            }
        }

        /// Waits for worker `w`'s result of the current step (which it has started).
        pub(super) fn recv(&self, w: usize) -> (Block, Outcome) {
            let slot = &self.shared.slots[w];
            let h = &self.handles[w];
            wait_until(
                || slot.done.load(Ordering::Acquire) == self.epoch || h.is_finished(),
                || thread::park_timeout(Duration::from_millis(10)),
            );
            match std::mem::replace(&mut *lock(&slot.cell), Cell::Idle) {
                Cell::Done(block, outcome) if slot.done.load(Ordering::Acquire) == self.epoch => {
                    (block, outcome)
                }
                // The worker catches every panic of a step, so it only exits on shutdown.
                _ => panic!("VecEnv worker {} exited without returning its block", w + 1),
            }
        }
    }

    impl Drop for Pool {
        fn drop(&mut self) {
            self.shared.shutdown.store(true, Ordering::Release);
            for h in &self.handles {
                h.thread().unpark();
            }
            for h in self.handles.drain(..) {
                let _ = h.join();
            }
        }
    }

    /// Worker `w`'s loop: wait for a job, step it, return it; exit on shutdown.
    fn run(shared: &Shared, w: usize) {
        let slot = &shared.slots[w];
        let mut seen = 0u64;
        loop {
            wait_until(
                || {
                    slot.go.load(Ordering::Acquire) != seen
                        || shared.shutdown.load(Ordering::Acquire)
                },
                thread::park,
            );
            let go = slot.go.load(Ordering::Acquire);
            if go == seen {
                return; // shutdown, and no job pending
            }
            seen = go;
            // The job in the cell may be newer than `go` as read (the caller took that one back
            // and sent the next), or gone (taken back): its own epoch is the one to answer.
            let job = {
                let mut cell = lock(&slot.cell);
                match std::mem::replace(&mut *cell, Cell::Idle) {
                    Cell::Job(block, caller, epoch) => Some((block, caller, epoch)),
                    other => {
                        *cell = other;
                        None
                    }
                }
            };
            let Some((mut block, caller, epoch)) = job else {
                continue;
            };
            seen = epoch;
            let outcome = panic::catch_unwind(AssertUnwindSafe(|| {
                block.step_own(shared.agents, shared.obs_per_env)
            }));
            *lock(&slot.cell) = Cell::Done(block, outcome);
            slot.done.store(epoch, Ordering::Release);
            caller.unpark();
        }
    }

    #[cfg(test)]
    pub(super) fn shared_weak(p: &Pool) -> std::sync::Weak<impl Sized + use<>> {
        Arc::downgrade(&p.shared)
    }
}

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
        fn make(&self, _: NpcRole, _: &crate::hfo::tasks::NpcParams) -> Box<dyn Npc> {
            Box::new(PanicNpc)
        }
    }

    fn noops(v: &VecEnv) -> Vec<Action> {
        vec![Action::NoOp; v.len() * v.env(0).agent_ids().len()]
    }

    #[test]
    fn drop_joins_the_workers_whether_spinning_or_parked() {
        let t = TaskConfig::preset("empty-goal").unwrap();
        for sleep_ms in [0u64, 20] {
            let mut v = VecEnv::new(&t, 6, 3).unwrap();
            assert_eq!(v.threads(), 3);
            let weak = pool::shared_weak(v.pool.as_ref().unwrap());
            v.reset(1).unwrap();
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

    #[test]
    fn a_panic_in_a_worker_reaches_the_caller_and_the_vec_env_still_drops() {
        let t = TaskConfig::preset("against-keeper").unwrap();
        let mut v = VecEnv::new(&t, 4, 2).unwrap();
        assert_eq!(v.blocks.len(), 2);
        // Env 3 (worker block) gets NPCs that panic on their first command.
        v.blocks[1].envs[1] = Env::with_npcs(t.clone(), Box::new(PanicNpcs)).unwrap();
        v.reset(2).unwrap();
        let acts = noops(&v);
        let r = panic::catch_unwind(AssertUnwindSafe(|| v.step(&acts)));
        assert!(r.is_err(), "the worker's panic must reach the caller");
        // Every block came back.
        assert_eq!(v.envs().count(), 4);
        let weak = pool::shared_weak(v.pool.as_ref().unwrap());
        drop(v);
        assert_eq!(weak.strong_count(), 0);
    }
}
