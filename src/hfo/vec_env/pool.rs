//! The worker pool of [`super::VecEnv`] (feature `parallel`): one persistent thread per block.
//!
//! # How it works, and the `unsafe` invariants
//!
//! Worker `w` builds its block's envs when it starts (sent back once through a channel) and then
//! runs jobs (a step, or a reset from a root seed). It has a slot of two cache-line groups: one the
//! caller writes (the job: the epoch counter `job`, its kind and the block's pointers) and one the
//! worker writes (`done`). A job is:
//!
//! 1. The caller writes each worker's block pointers (its envs, its actions, its part of each flat
//!    buffer: disjoint ranges, split with `chunks_mut`), then stores the step's epoch in `job`,
//!    and unparks the worker only if it said it sleeps.
//! 2. The worker, spinning on `job` (busy for a few µs, then yielding the core, for up to `SPIN`,
//!    then parking), claims the job by a compare-exchange `e → e | TAKEN`, steps the block in
//!    place, and stores `e` in `done` (with a failure bit when the block returned an error or
//!    panicked; the error itself waits in a mutex-guarded cell).
//! 3. The caller steps block 0, then for each worker either claims the job itself by the same
//!    compare-exchange (the worker has not started it: it then finds the job taken and waits for
//!    the next) or waits for `done == e`; only then does `step` return.
//!
//! So a step costs the caller a store and a compare-exchange per worker and a load of `done`,
//! and no copies: about three cache-line transfers per worker.
//!
//! The one `unsafe` operation: rebuilding a block's slices from its pointers
//! (`RawBlock::block`) by the one thread that claimed the job. The invariants that make it sound
//! are stated there; `Pool::run` upholds them by holding the `&mut` borrows of the whole
//! `VecEnv` for the call and by not returning (nor unwinding) before every published job has been
//! claimed by itself or reported done.

use std::hint::spin_loop;
use std::panic::{self, AssertUnwindSafe};
use std::ptr;
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::{self, JoinHandle, Thread};
use std::time::{Duration, Instant};

use super::{Action, Autoreset, BlockMut, EnvError, Failed, Job, NpcFactory, Out};
use crate::hfo::env::{Env, StepInfo};
use crate::hfo::tasks::TaskConfig;

/// How long a waiting thread spins before it parks. A step call follows the previous one
/// within microseconds in a training loop, so a worker is normally still spinning when the next
/// step starts and reacts within a fraction of a microsecond; parked, it needs a futex wake
/// (about 10 µs on a VM).
const SPIN: Duration = Duration::from_micros(50);

/// Busy-wait iterations (`spin_loop` hints) before a waiter starts yielding its core.
const BUSY_SPINS: u32 = 512;

/// Set in `job` once the job of that epoch has been claimed.
const TAKEN: u64 = 1 << 63;

/// A worker's envs, built on its thread.
type BuiltEnvs = Result<Vec<Env>, EnvError>;

/// A worker's result when it is not `Ok(())`: the block's error, or a panic's payload.
type Outcome = std::thread::Result<Result<(), Failed>>;

// What the raw pointers below carry across threads must be able to go there.
const _: fn() = || {
    fn send<T: Send>() {}
    fn sync<T: Sync>() {}
    send::<Env>();
    send::<StepInfo>();
    send::<EnvError>();
    sync::<Action>();
};

/// A block as raw parts, for the thread that claims its job.
#[derive(Clone, Copy)]
struct RawBlock {
    first: usize,
    envs: *mut Env,
    n: usize,
    actions: *const Action,
    n_actions: usize,
    obs: *mut f32,
    rewards: *mut f32,
    infos: *mut StepInfo,
    term: *mut bool,
    trunc: *mut bool,
    pending: *mut bool,
}

impl RawBlock {
    fn new(b: BlockMut<'_>) -> RawBlock {
        RawBlock {
            first: b.first,
            n: b.envs.len(),
            envs: b.envs.as_mut_ptr(),
            n_actions: b.actions.len(),
            actions: b.actions.as_ptr(),
            obs: b.out.obs.as_mut_ptr(),
            rewards: b.out.rewards.as_mut_ptr(),
            infos: b.out.infos.as_mut_ptr(),
            term: b.out.term.as_mut_ptr(),
            trunc: b.out.trunc.as_mut_ptr(),
            pending: b.out.pending.as_mut_ptr(),
        }
    }

    /// The block again, `a` agents and `ope` observation values per env.
    ///
    /// # Safety
    /// `self` was made by [`RawBlock::new`] from a block of the `Pool::run` call that is
    /// still running (so the slices are alive and that call's `&mut` borrows keep everyone
    /// else off them), the blocks of one call are disjoint (`chunks_mut`), and the calling
    /// thread has claimed this block's job (the `e → e | TAKEN` compare-exchange succeeded),
    /// so no other thread rebuilds or touches it until the step call returns; `a` and `ope`
    /// are the values the block was split with.
    unsafe fn block<'a>(self, a: usize, ope: usize) -> BlockMut<'a> {
        debug_assert!(self.n_actions == 0 || self.n_actions == self.n * a);
        let n = self.n;
        // SAFETY: as stated above; each pointer and length is that of a live, exclusively
        // owned slice.
        unsafe {
            BlockMut {
                first: self.first,
                envs: std::slice::from_raw_parts_mut(self.envs, n),
                actions: std::slice::from_raw_parts(self.actions, self.n_actions),
                out: Out {
                    obs: std::slice::from_raw_parts_mut(self.obs, n * ope),
                    rewards: std::slice::from_raw_parts_mut(self.rewards, n * a),
                    infos: std::slice::from_raw_parts_mut(self.infos, n),
                    term: std::slice::from_raw_parts_mut(self.term, n),
                    trunc: std::slice::from_raw_parts_mut(self.trunc, n),
                    pending: std::slice::from_raw_parts_mut(self.pending, n),
                },
            }
        }
    }
}

/// What the caller writes: the job's epoch and the block's pointers.
#[repr(align(128))]
struct ToWorker {
    /// Epoch of the latest job, `| TAKEN` once claimed.
    job: AtomicU64,
    /// 0: same-step step; 1: reset from `seed`; 2: reset to the next trial; 3: next-step step.
    kind: AtomicU64,
    seed: AtomicU64,
    first: AtomicUsize,
    envs: AtomicPtr<Env>,
    n: AtomicUsize,
    actions: AtomicPtr<Action>,
    n_actions: AtomicUsize,
    obs: AtomicPtr<f32>,
    rewards: AtomicPtr<f32>,
    infos: AtomicPtr<StepInfo>,
    term: AtomicPtr<bool>,
    trunc: AtomicPtr<bool>,
    pending: AtomicPtr<bool>,
    /// The worker is parked or about to park: the caller must unpark it.
    sleeping: AtomicBool,
}

/// What the worker writes.
#[repr(align(128))]
struct ToCaller {
    /// `epoch << 1 | failed` of the last job the worker finished.
    done: AtomicU64,
    /// The failure of that job (when the bit is set).
    failure: Mutex<Option<Outcome>>,
}

struct Slot {
    to_worker: ToWorker,
    to_caller: ToCaller,
}

impl Slot {
    /// Publishes `job` of `b` as the job of epoch `e` (the slot's previous job is finished).
    fn publish(&self, b: RawBlock, job: Job, e: u64) {
        let t = &self.to_worker;
        let (kind, seed) = match job {
            Job::Step(Autoreset::SameStep) => (0, 0),
            Job::Reset(Some(seed)) => (1, seed),
            Job::Reset(None) => (2, 0),
            Job::Step(Autoreset::NextStep) => (3, 0),
        };
        t.kind.store(kind, Ordering::Relaxed);
        t.seed.store(seed, Ordering::Relaxed);
        t.first.store(b.first, Ordering::Relaxed);
        t.envs.store(b.envs, Ordering::Relaxed);
        t.n.store(b.n, Ordering::Relaxed);
        t.actions.store(b.actions.cast_mut(), Ordering::Relaxed);
        t.n_actions.store(b.n_actions, Ordering::Relaxed);
        t.obs.store(b.obs, Ordering::Relaxed);
        t.rewards.store(b.rewards, Ordering::Relaxed);
        t.infos.store(b.infos, Ordering::Relaxed);
        t.term.store(b.term, Ordering::Relaxed);
        t.trunc.store(b.trunc, Ordering::Relaxed);
        t.pending.store(b.pending, Ordering::Relaxed);
        // SeqCst: ordered before the `sleeping` load that follows (see `wait_until`).
        t.job.store(e, Ordering::SeqCst);
    }

    /// Claims the job of epoch `e`; true if this thread got it. Acquire: the pointers stored
    /// before `job` are visible after.
    fn claim(&self, e: u64) -> bool {
        self.to_worker
            .job
            .compare_exchange(e, e | TAKEN, Ordering::Acquire, Ordering::Relaxed)
            .is_ok()
    }

    /// The published block and job (read after a successful `claim`).
    fn raw(&self) -> (RawBlock, Job) {
        let t = &self.to_worker;
        let job = match t.kind.load(Ordering::Relaxed) {
            0 => Job::Step(Autoreset::SameStep),
            1 => Job::Reset(Some(t.seed.load(Ordering::Relaxed))),
            2 => Job::Reset(None),
            _ => Job::Step(Autoreset::NextStep),
        };
        let raw = RawBlock {
            first: t.first.load(Ordering::Relaxed),
            envs: t.envs.load(Ordering::Relaxed),
            n: t.n.load(Ordering::Relaxed),
            actions: t.actions.load(Ordering::Relaxed),
            n_actions: t.n_actions.load(Ordering::Relaxed),
            obs: t.obs.load(Ordering::Relaxed),
            rewards: t.rewards.load(Ordering::Relaxed),
            infos: t.infos.load(Ordering::Relaxed),
            term: t.term.load(Ordering::Relaxed),
            trunc: t.trunc.load(Ordering::Relaxed),
            pending: t.pending.load(Ordering::Relaxed),
        };
        (raw, job)
    }
}

struct Shared {
    slots: Vec<Slot>,
    shutdown: AtomicBool,
    /// The caller is parked or about to park, waiting for a `done`.
    caller_sleeping: AtomicBool,
    /// The thread to unpark then.
    caller: Mutex<Option<Thread>>,
    agents: usize,
    obs_per_env: usize,
}

pub(super) struct Pool {
    shared: Arc<Shared>,
    handles: Vec<JoinHandle<()>>,
    epoch: u64,
}

/// Waits until `ready`: busy-spins, then yields the core (so that a descheduled partner thread
/// can run) for up to [`SPIN`], then calls `prepare` once, sets `sleeping` and calls `park`
/// (rechecking `ready` in between, so that a partner that sets the awaited value and then reads
/// `sleeping`, SeqCst both, either is seen here or sees `sleeping` and unparks).
fn wait_until(
    mut ready: impl FnMut() -> bool,
    sleeping: &AtomicBool,
    prepare: impl FnOnce(),
    park: impl Fn(),
) {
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
    prepare();
    loop {
        sleeping.store(true, Ordering::SeqCst);
        if ready() {
            sleeping.store(false, Ordering::Relaxed);
            return;
        }
        park();
        sleeping.store(false, Ordering::Relaxed);
        if ready() {
            return;
        }
    }
}

impl Pool {
    /// `workers` threads, worker `w` building envs `(w + 1) * chunk ..` (at most `chunk`, up
    /// to `n`) of `task`, which come back in worker order; `None` if the OS refuses a thread
    /// (those already started are stopped).
    pub(super) fn new(
        workers: usize,
        agents: usize,
        obs_per_env: usize,
        task: &TaskConfig,
        npcs: &Arc<dyn NpcFactory>,
        chunk: usize,
        n: usize,
    ) -> Option<(Pool, Vec<BuiltEnvs>)> {
        let slot = || Slot {
            to_worker: ToWorker {
                job: AtomicU64::new(0),
                kind: AtomicU64::new(0),
                seed: AtomicU64::new(0),
                first: AtomicUsize::new(0),
                envs: AtomicPtr::new(ptr::null_mut()),
                n: AtomicUsize::new(0),
                actions: AtomicPtr::new(ptr::null_mut()),
                n_actions: AtomicUsize::new(0),
                obs: AtomicPtr::new(ptr::null_mut()),
                rewards: AtomicPtr::new(ptr::null_mut()),
                infos: AtomicPtr::new(ptr::null_mut()),
                term: AtomicPtr::new(ptr::null_mut()),
                trunc: AtomicPtr::new(ptr::null_mut()),
                pending: AtomicPtr::new(ptr::null_mut()),
                sleeping: AtomicBool::new(false),
            },
            to_caller: ToCaller {
                done: AtomicU64::new(0),
                failure: Mutex::new(None),
            },
        };
        let shared = Arc::new(Shared {
            slots: (0..workers).map(|_| slot()).collect(),
            shutdown: AtomicBool::new(false),
            caller_sleeping: AtomicBool::new(false),
            caller: Mutex::new(None),
            agents,
            obs_per_env,
        });
        let mut pool = Pool {
            shared,
            handles: Vec::with_capacity(workers),
            epoch: 0,
        };
        let (tx, rx) = std::sync::mpsc::channel();
        for w in 0..workers {
            let shared = Arc::clone(&pool.shared);
            let (tx, task, npcs) = (tx.clone(), task.clone(), Arc::clone(npcs));
            let count = chunk.min(n - (w + 1) * chunk);
            let h = thread::Builder::new()
                .name(format!("vec-env-{}", w + 1))
                .spawn(move || {
                    let envs: BuiltEnvs = (0..count)
                        .map(|_| Env::with_npcs(task.clone(), Box::new(Arc::clone(&npcs))))
                        .collect();
                    let _ = tx.send((w, envs));
                    drop((tx, task, npcs));
                    run(&shared, w)
                })
                .ok()?; // dropping `pool` stops the workers started so far
            pool.handles.push(h);
        }
        drop(tx);
        let mut blocks: Vec<Option<BuiltEnvs>> = (0..workers).map(|_| None).collect();
        for _ in 0..workers {
            // Fails only if a worker panicked in `Env::new`; so would this thread have.
            let (w, envs) = rx
                .recv()
                .expect("a VecEnv worker panicked building its envs");
            blocks[w] = Some(envs);
        }
        Some((pool, blocks.into_iter().flatten().collect()))
    }

    pub(super) fn workers(&self) -> usize {
        self.handles.len()
    }

    /// Runs `job` on `all` in blocks of `chunk`: block 0 here, block `w + 1` on worker `w` (or
    /// here, if the worker has not claimed it by the time block 0 is done). Returns the first
    /// panic (resumed), else the first error, in block order.
    pub(super) fn run(
        &mut self,
        all: BlockMut<'_>,
        chunk: usize,
        job: Job,
    ) -> Result<(), EnvError> {
        let (a, ope) = (self.shared.agents, self.shared.obs_per_env);
        self.epoch += 1;
        let e = self.epoch;
        let BlockMut {
            envs, actions, out, ..
        } = all;
        // (No actions for a reset: every block gets an empty slice.)
        let actions = actions.chunks(chunk * a).chain(std::iter::repeat(&[][..]));
        let mut blocks = envs
            .chunks_mut(chunk)
            .zip(actions)
            .zip(out.obs.chunks_mut(chunk * ope))
            .zip(out.rewards.chunks_mut(chunk * a))
            .zip(out.infos.chunks_mut(chunk))
            .zip(out.term.chunks_mut(chunk))
            .zip(out.trunc.chunks_mut(chunk))
            .zip(out.pending.chunks_mut(chunk))
            .enumerate()
            .map(
                |(b, (((((((envs, actions), obs), rewards), infos), term), trunc), pending))| {
                    BlockMut {
                        first: b * chunk,
                        envs,
                        actions,
                        out: Out {
                            obs,
                            rewards,
                            infos,
                            term,
                            trunc,
                            pending,
                        },
                    }
                },
            );
        let Some(own) = blocks.next() else {
            return Ok(());
        };
        // `VecEnv::new` made one worker per block but the first.
        debug_assert_eq!(own.envs.len(), chunk);
        let mut published = 0;
        for (slot, (b, h)) in self.shared.slots.iter().zip(blocks.zip(&self.handles)) {
            slot.publish(RawBlock::new(b), job, e);
            if slot.to_worker.sleeping.load(Ordering::SeqCst) {
                h.thread().unpark();
            }
            published += 1;
        }
        // From here until every job is accounted for, nothing may unwind out of this call:
        // block 0 and reclaimed blocks run under `catch_unwind`, and the waits do not panic.
        let mut acc: Outcome = panic::catch_unwind(AssertUnwindSafe(|| own.run(job, a, ope)));
        for (slot, h) in self.shared.slots.iter().zip(&self.handles).take(published) {
            let r: Outcome = if slot.claim(e) {
                // The worker has not started it: step it here.
                let (raw, job) = slot.raw();
                panic::catch_unwind(AssertUnwindSafe(|| {
                    // SAFETY: published above by this call from a `chunks_mut` block of
                    // `all`, whose borrows this call holds; claimed just now by this thread.
                    unsafe { raw.block(a, ope) }.run(job, a, ope)
                }))
            } else {
                self.wait_done(slot, h, e)
            };
            acc = match (acc, r) {
                (Err(p), _) | (Ok(_), Err(p)) => Err(p),
                (Ok(Err(f)), Ok(_)) => Ok(Err(f)),
                (Ok(Ok(())), r) => r,
            };
        }
        match acc {
            Ok(r) => r.map_err(|f| f.first),
            Err(p) => panic::resume_unwind(p),
        }
    }

    /// Waits until the worker of `slot` has finished the job of epoch `e`, which it claimed.
    fn wait_done(&self, slot: &Slot, h: &JoinHandle<()>, e: u64) -> Outcome {
        let done = &slot.to_caller.done;
        let ready = || done.load(Ordering::SeqCst) >> 1 == e || h.is_finished();
        wait_until(
            ready,
            &self.shared.caller_sleeping,
            // Before `caller_sleeping` is set: the worker reads this once it sees that set.
            || *lock(&self.shared.caller) = Some(thread::current()),
            || thread::park_timeout(Duration::from_millis(10)),
        );
        let d = done.load(Ordering::Acquire);
        if d >> 1 != e {
            // Unreachable: the worker catches every panic of a step and exits only on
            // shutdown. Reported as a panic once the other blocks are done.
            return Err(Box::new("VecEnv worker thread exited during a step"));
        }
        if d & 1 == 0 {
            Ok(Ok(()))
        } else {
            lock(&slot.to_caller.failure).take().unwrap_or(Ok(Ok(())))
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    // Nothing panics while these locks are held, so a poisoned lock still holds a valid value.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Drop for Pool {
    fn drop(&mut self) {
        self.shared.shutdown.store(true, Ordering::SeqCst);
        for h in &self.handles {
            h.thread().unpark();
        }
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

/// Worker `w`'s loop: wait for a job, claim it, step it in place, report; exit on shutdown.
fn run(shared: &Shared, w: usize) {
    let slot = &shared.slots[w];
    let (a, ope) = (shared.agents, shared.obs_per_env);
    let mut seen = 0u64;
    loop {
        let mut e = 0;
        wait_until(
            || {
                let j = slot.to_worker.job.load(Ordering::SeqCst);
                if j & TAKEN == 0 && j > seen {
                    e = j;
                    return true;
                }
                shared.shutdown.load(Ordering::SeqCst)
            },
            &slot.to_worker.sleeping,
            || {},
            thread::park,
        );
        if e == 0 {
            return; // shutdown, no job pending
        }
        seen = e;
        if !slot.claim(e) {
            continue; // the caller stepped it itself (or has moved on to the next epoch)
        }
        let (raw, job) = slot.raw();
        let outcome: Outcome = panic::catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: published by the running `Pool::run` call of epoch `e` (which waits
            // for this `done` before it returns), claimed just now by this thread.
            unsafe { raw.block(a, ope) }.run(job, a, ope)
        }));
        let failed = !matches!(outcome, Ok(Ok(())));
        if failed {
            *lock(&slot.to_caller.failure) = Some(outcome);
        }
        slot.to_caller
            .done
            .store(e << 1 | failed as u64, Ordering::SeqCst);
        if shared.caller_sleeping.load(Ordering::SeqCst)
            && let Some(t) = lock(&shared.caller).as_ref()
        {
            t.unpark();
        }
    }
}

#[cfg(test)]
pub(super) fn shared_weak(p: &Pool) -> std::sync::Weak<impl Sized + use<>> {
    Arc::downgrade(&p.shared)
}
