//! A seeded fuzz and soak harness over the whole HFO layer (`halffield fuzz`).
//!
//! # How it works
//! 1. A run is a sequence of **cases**. Case `c` of root seed `S` draws everything from its own
//!    stream (`Seed(S).child(Stream::Policy, c)`), so any case can be replayed on its own
//!    (`halffield fuzz --seed S --case c`) and a violation's reproducer is the seed, the case and
//!    the step within it.
//! 2. A case draws a random *valid* task ([`random_task`]): 1–4 offense and 0–4 defense players,
//!    each side split at random between controlled agents and scripted players, the goalie played
//!    by an agent or not, either feature set, any reward, step mode and success rule, random NPC
//!    weakening, random referee limits (frames per trial, untouched time, trial and frame limits
//!    that finish the run), ball ranges, `deterministic` on or off. It then drives either one
//!    [`Env`] or a [`VecEnv`] of 1–5 envs on 1–3 threads with random interleavings of `step`,
//!    `reset(None)` and `reset(Some(seed))`, and random actions of every kind ([`random_action`]):
//!    ordinary parameters, out of range, huge (±1e9, ±f64::MAX), negative zero, subnormal, NaN
//!    and ±inf. Errors that the API documents (an [`ActionError`](crate::hfo::ActionError) for a
//!    non-finite parameter, `NeedsReset`, `Finished`) are counted and answered the way a caller
//!    would (a reset); any other error is a violation.
//! 3. After every successful step (of each env of a `VecEnv`) [`check_step`] checks the
//!    invariants: finite state; ball within the field plus max(5 m, two maximal ball moves: HFO's
//!    out-of-bounds test is one cycle late) until the run is finished, players within the field plus
//!    5 m plus what their maximal speed allows since the trial started (HFO never clamps players:
//!    rcssserver's pitch margin only applies to set plays); ball and player speeds within the
//!    server's limits; stamina, effort, recovery and capacity in their ranges; every observation
//!    inside [`Env::observation_spec`]'s bounds; finite rewards; never `terminated` and
//!    `truncated` together; the status agrees with the referee's message
//!    ([`Status::from_message`], `ServerDown` once the run is finished), a terminal status ends the
//!    episode and `InGame` does not (except the `Kickable` success rule's own ending), success only
//!    on an ending step.
//! 4. Determinism: in one case out of [`DETERMINISM_EVERY`], a random window of steps is hashed
//!    (bit patterns of observations, rewards, flags, statuses and the full state) and the case is
//!    run again from its seed up to the window's end; the hashes must agree bit for bit.
//! 5. Each case runs under `catch_unwind`: a panic is reported (with its message) as a violation
//!    and the run goes on with the next case. Resident memory is read from `/proc/self/status`
//!    (`VmRSS`) at the start, after the first case and at the end.

use std::panic::{self, AssertUnwindSafe};

use serde::Serialize;

use crate::hfo::actions::Action;
use crate::hfo::env::{Env, EnvError, StepInfo};
use crate::hfo::features::FeatureSet;
use crate::hfo::rewards::RewardKind;
use crate::hfo::tasks::{StepMode, SuccessRule, TaskConfig};
use crate::hfo::vec_env::VecEnv;
use crate::hfo::{Status, spec::ObservationSpec};
use crate::seed::{Rng, Seed, Stream};
use crate::sim::MatchState;
use crate::sim::config::SimConfig;
use crate::sim::field::HALF_LENGTH;

/// One case in this many gets a determinism spot check (its window is replayed).
pub const DETERMINISM_EVERY: u64 = 8;

/// Half-width of the pitch, m.
const HALF_WIDTH: f64 = 34.0;

/// Margin beyond the field lines, m (rcssserver's `pitch_margin`).
const MARGIN: f64 = 5.0;

/// What to run.
#[derive(Clone, Debug)]
pub struct FuzzConfig {
    /// Root seed.
    pub seed: u64,
    /// Stop once this many env steps are done (a case is always finished).
    pub steps: u64,
    /// Run only this case (a reproducer), ignoring `steps`.
    pub case: Option<u64>,
    /// Longest case, in `step`/`reset` calls.
    pub max_case_calls: u64,
}

impl Default for FuzzConfig {
    fn default() -> Self {
        FuzzConfig {
            seed: 0,
            steps: 100_000,
            case: None,
            max_case_calls: 3_000,
        }
    }
}

/// An invariant that did not hold, or a panic, with its reproducer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Violation {
    /// Root seed of the run.
    pub seed: u64,
    /// Case index (`halffield fuzz --seed SEED --case CASE` replays it).
    pub case: u64,
    /// Call index within the case (`None` when the case could not start).
    pub step: Option<u64>,
    /// What went wrong.
    pub what: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.step {
            Some(s) => write!(f, "case {} step {s}: {}", self.case, self.what)?,
            None => write!(f, "case {}: {}", self.case, self.what)?,
        }
        write!(
            f,
            " (reproduce: halffield fuzz --seed {} --case {})",
            self.seed, self.case
        )
    }
}

/// Counts of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FuzzReport {
    /// Root seed.
    pub seed: u64,
    /// Cases run.
    pub cases: u64,
    /// Env steps (a `VecEnv` step of n envs counts n), determinism replays excluded.
    pub steps: u64,
    /// `step` calls (on an `Env` or a `VecEnv`).
    pub step_calls: u64,
    /// `reset` calls.
    pub resets: u64,
    /// Episodes ended (terminated or truncated).
    pub episodes: u64,
    /// Cases run on a `VecEnv`.
    pub vec_env_cases: u64,
    /// Tasks the env refused with a typed error (configs the generator made invalid on purpose).
    pub rejected_tasks: u64,
    /// Steps refused with the documented typed errors (non-finite parameters, `NeedsReset`,
    /// `Finished`).
    pub typed_errors: u64,
    /// Determinism windows replayed and compared.
    pub determinism_checks: u64,
    /// Panics caught.
    pub panics: u64,
    /// Violations (panics included), at most [`FuzzReport::MAX_KEPT`] kept.
    pub violations: Vec<Violation>,
    /// Violations in all.
    pub violation_count: u64,
    /// Resident memory at the start, KiB.
    pub rss_start_kib: u64,
    /// Resident memory after the first case, KiB.
    pub rss_warm_kib: u64,
    /// Resident memory at the end, KiB.
    pub rss_end_kib: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

impl FuzzReport {
    /// Violations kept in [`FuzzReport::violations`].
    pub const MAX_KEPT: usize = 100;

    fn violate(&mut self, v: Violation) {
        self.violation_count += 1;
        if self.violations.len() < Self::MAX_KEPT {
            self.violations.push(v);
        }
    }
}

/// Resident set size of this process, KiB (`VmRSS` of `/proc/self/status`; 0 where unavailable).
pub fn resident_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmRSS:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        })
        .unwrap_or(0)
}

/// The seed of case `case` of root `seed`.
pub fn case_seed(seed: u64, case: u64) -> u64 {
    Seed(seed).child(Stream::Policy, case).0
}

/// Runs the fuzzer; `progress(report)` is called after every case.
pub fn run(cfg: &FuzzConfig, mut progress: impl FnMut(&FuzzReport)) -> FuzzReport {
    let t0 = std::time::Instant::now();
    let mut rep = FuzzReport {
        seed: cfg.seed,
        rss_start_kib: resident_kib(),
        ..FuzzReport::default()
    };
    let cases: Box<dyn Iterator<Item = u64>> = match cfg.case {
        Some(c) => Box::new(std::iter::once(c)),
        None => Box::new(0..),
    };
    for case in cases {
        if cfg.case.is_none() && rep.steps >= cfg.steps {
            break;
        }
        let mut tally = Tally::default();
        let r = panic::catch_unwind(AssertUnwindSafe(|| run_case(cfg, case, &mut tally, None)));
        rep.cases += 1;
        rep.steps += tally.steps;
        rep.step_calls += tally.step_calls;
        rep.resets += tally.resets;
        rep.episodes += tally.episodes;
        rep.vec_env_cases += tally.vec_env as u64;
        rep.rejected_tasks += tally.rejected as u64;
        rep.typed_errors += tally.typed_errors;
        let at = |what: String, step: Option<u64>| Violation {
            seed: cfg.seed,
            case,
            step,
            what,
        };
        match r {
            Ok(outcome) => {
                for (step, what) in tally.violations {
                    rep.violate(at(what, Some(step)));
                }
                if let Some((window, hashes)) = outcome {
                    // Replay the case up to the window's end and compare.
                    let mut again = Tally::default();
                    let r2 = panic::catch_unwind(AssertUnwindSafe(|| {
                        run_case(cfg, case, &mut again, Some(window))
                    }));
                    rep.determinism_checks += 1;
                    match r2 {
                        Ok(Some((_, h2))) if h2 == hashes => {}
                        Ok(Some((_, h2))) => {
                            let k = hashes.iter().zip(&h2).position(|(a, b)| a != b);
                            let step = k.map(|k| window.0 + k as u64);
                            rep.violate(at(
                                format!(
                                    "not deterministic: replaying calls {}..{} from the case's seed gave different bits",
                                    window.0, window.1
                                ),
                                step,
                            ));
                        }
                        Ok(None) => {
                            rep.violate(at("the determinism replay ended early".into(), None))
                        }
                        Err(p) => {
                            rep.panics += 1;
                            rep.violate(at(
                                format!("panic in the determinism replay: {}", panic_text(&*p)),
                                None,
                            ));
                        }
                    }
                }
            }
            Err(p) => {
                rep.panics += 1;
                let step = tally.current;
                rep.violate(at(format!("panic: {}", panic_text(&*p)), Some(step)));
            }
        }
        if rep.cases == 1 {
            rep.rss_warm_kib = resident_kib();
        }
        rep.seconds = t0.elapsed().as_secs_f64();
        progress(&rep);
    }
    rep.rss_end_kib = resident_kib();
    rep.seconds = t0.elapsed().as_secs_f64();
    rep
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(non-string payload)".into())
}

#[derive(Default)]
struct Tally {
    steps: u64,
    step_calls: u64,
    resets: u64,
    episodes: u64,
    vec_env: bool,
    rejected: bool,
    typed_errors: u64,
    /// The call being made (for a panic's reproducer).
    current: u64,
    violations: Vec<(u64, String)>,
}

/// The window `[from, to)` of calls a determinism check hashes, and one hash per call.
type Window = ((u64, u64), Vec<u64>);

/// A parameter as a fuzzer sends it: ordinary, out of range, extreme, non-finite.
pub fn param(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    match rng.below(24) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => [
            1e9,
            -1e9,
            f64::MAX,
            f64::MIN,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
        ][rng.below(8) as usize],
        4 | 5 => rng.uniform(10.0 * lo - 10.0, 10.0 * hi + 10.0),
        _ => rng.uniform(lo, hi),
    }
}

/// A random action of any level with fuzzed parameters.
pub fn random_action(rng: &mut Rng) -> Action {
    match rng.below(20) {
        0 => Action::Dash {
            power: param(rng, -100.0, 100.0),
            direction: param(rng, -180.0, 180.0),
        },
        1 => Action::Turn {
            direction: param(rng, -180.0, 180.0),
        },
        2 => Action::Tackle {
            direction: param(rng, -180.0, 180.0),
        },
        3 => Action::Kick {
            power: param(rng, 0.0, 100.0),
            direction: param(rng, -180.0, 180.0),
        },
        4 => Action::KickTo {
            x: param(rng, -1.0, 1.0),
            y: param(rng, -1.0, 1.0),
            speed: param(rng, 0.0, 3.0),
        },
        5 => Action::MoveTo {
            x: param(rng, -1.0, 1.0),
            y: param(rng, -1.0, 1.0),
        },
        6 => Action::DribbleTo {
            x: param(rng, -1.0, 1.0),
            y: param(rng, -1.0, 1.0),
        },
        7 => Action::Intercept,
        8 => Action::Move,
        9 => Action::Shoot,
        10 => Action::Pass {
            unum: param(rng, 0.0, 12.0),
        },
        11 => Action::Dribble,
        12 => Action::Catch,
        13 => Action::NoOp,
        14 => Action::Quit,
        15 => Action::ReduceAngleToGoal,
        16 => Action::MarkPlayer {
            unum: param(rng, 0.0, 12.0),
        },
        17 => Action::DefendGoal,
        18 => Action::GoToBall,
        _ => Action::Reorient,
    }
}

/// A random task: mostly valid, 1–4 offense and 0–4 defense players.
pub fn random_task(rng: &mut Rng) -> TaskConfig {
    let off = 1 + rng.below(4) as usize;
    let def = rng.below(5) as usize;
    let mut offense_agents = rng.below(off as u64 + 1) as usize;
    let defense_agents = rng.below(def as u64 + 1) as usize;
    if offense_agents + defense_agents == 0 {
        offense_agents = 1;
    }
    let reward = [
        RewardKind::Sparse,
        RewardKind::EmptyGoal,
        RewardKind::ScoreGoal,
        RewardKind::HausknechtStone,
        RewardKind::ThesisGoToBall,
        RewardKind::ThesisBallToGoal,
        RewardKind::ThesisPenalty,
    ][rng.below(7) as usize];
    let step_mode = if rng.bernoulli(0.5) {
        StepMode::Hfo
    } else {
        StepMode::Clean
    };
    let mut t = TaskConfig {
        name: "fuzz".into(),
        description: String::new(),
        offense_agents,
        offense_npcs: off - offense_agents,
        defense_agents,
        defense_npcs: def - defense_agents,
        agent_play_goalie: defense_agents > 0 && rng.bernoulli(0.5),
        features: if rng.bernoulli(0.5) {
            FeatureSet::Low
        } else {
            FeatureSet::High
        },
        reward,
        terminal_quirk: step_mode == StepMode::Hfo
            && matches!(reward, RewardKind::EmptyGoal | RewardKind::ScoreGoal)
            && rng.bernoulli(0.5),
        step_mode,
        success: if rng.bernoulli(0.2) {
            SuccessRule::Kickable
        } else {
            SuccessRule::Goal
        },
        ..TaskConfig::default()
    };
    t.npc.goalie_noop_prob = rng.uniform(0.0, 1.0) * rng.below(2) as f64;
    t.npc.goalie_noop_seed_code = rng.bernoulli(0.1);
    t.npc.goalie_ball_noise = rng.uniform(0.0, 2.0) * rng.below(2) as f64;
    t.fullstate = rng.bernoulli(0.5);
    let mut sim = SimConfig {
        deterministic: rng.bernoulli(0.3),
        ..SimConfig::default()
    };
    let h = &mut sim.hfo;
    h.max_trial_time = [0, 30, 100, 500, 1000][rng.below(5) as usize];
    h.max_untouched_time = [0, 10, 100][rng.below(3) as usize];
    h.max_trials = if rng.bernoulli(0.2) {
        1 + rng.below(4) as i64
    } else {
        -1
    };
    h.max_frames = if rng.bernoulli(0.1) {
        50 + rng.below(500) as i64
    } else {
        -1
    };
    h.offense_on_ball = rng.below(off as u64 + 1) as u32;
    let (a, b) = (rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0));
    (h.ball_x_min, h.ball_x_max) = (a.min(b), a.max(b));
    let (a, b) = (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    (h.ball_y_min, h.ball_y_max) = (a.min(b), a.max(b));
    t.sim = sim;
    t
}

/// Hash of bit patterns (FNV-1a over 64-bit words).
struct Hasher(u64);

impl Hasher {
    fn new() -> Hasher {
        Hasher(0xcbf2_9ce4_8422_2325)
    }
    fn u64(&mut self, v: u64) {
        self.0 ^= v;
        self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn state(&mut self, st: &MatchState) {
        self.u64(st.time);
        self.f64(st.ball.pos.x);
        self.f64(st.ball.pos.y);
        self.f64(st.ball.vel.x);
        self.f64(st.ball.vel.y);
        for p in &st.players {
            for v in [
                p.pos.x, p.pos.y, p.vel.x, p.vel.y, p.body, p.neck, p.stamina, p.effort,
                p.recovery, p.capacity,
            ] {
                self.f64(v);
            }
        }
    }
}

fn hash_step(
    obs: &[f32],
    rewards: &[f32],
    term: bool,
    trunc: bool,
    info: &StepInfo,
    st: Option<&MatchState>,
) -> u64 {
    let mut h = Hasher::new();
    for v in obs {
        h.u64(v.to_bits() as u64);
    }
    for v in rewards {
        h.u64(v.to_bits() as u64);
    }
    h.u64(term as u64 | (trunc as u64) << 1 | (info.success as u64) << 2);
    h.u64(info.status as u64);
    h.u64(info.cycle);
    h.u64(info.episode);
    if let Some(st) = st {
        h.state(st);
    }
    h.0
}

/// Checks every invariant of one env after a successful step; returns the first broken one.
pub fn check_step(
    env: &Env,
    spec: &ObservationSpec,
    obs: &[f32],
    rewards: &[f32],
    terminated: bool,
    truncated: bool,
    info: &StepInfo,
) -> Result<(), String> {
    if terminated && truncated {
        return Err("terminated and truncated both set".into());
    }
    if let Some(k) = rewards.iter().position(|r| !r.is_finite()) {
        return Err(format!("reward of agent {k} is {}", rewards[k]));
    }
    for (k, o) in obs.chunks(spec.dim.max(1)).enumerate() {
        if !spec.contains(o) {
            let bad = o
                .iter()
                .position(|v| !(v.is_finite() && *v >= spec.low - 1e-6 && *v <= spec.high + 1e-6));
            return Err(format!(
                "observation of agent {k} outside [{}, {}] (len {} of {}): feature {bad:?} = {:?}",
                spec.low,
                spec.high,
                o.len(),
                spec.dim,
                bad.map(|i| o[i])
            ));
        }
    }
    if obs.len() != spec.dim * env.agent_ids().len() {
        return Err(format!(
            "observation length {} ≠ {} × agents",
            obs.len(),
            spec.dim
        ));
    }
    // Status versus the referee.
    let st_done = env.state().is_some_and(|s| s.referee.finished);
    let from_msg = Status::from_message(info.referee);
    let kickable_end = env.task().success == SuccessRule::Kickable && info.success;
    // `ServerDown` once the run is finished; a terminal step whose hidden cycles (hfo mode) finish
    // the run still reports its own status.
    if info.status != from_msg && !(st_done && info.status == Status::ServerDown) {
        return Err(format!(
            "status {:?} but the referee said {:?} (finished: {st_done})",
            info.status, info.referee
        ));
    }
    let ended = terminated || truncated;
    if info.status.is_terminal() != ended && !(kickable_end && ended) {
        return Err(format!(
            "status {:?} with terminated {terminated}, truncated {truncated}",
            info.status
        ));
    }
    if truncated != matches!(info.status, Status::OutOfTime | Status::ServerDown) {
        return Err(format!(
            "truncated {truncated} with status {:?}",
            info.status
        ));
    }
    if info.success && !ended {
        return Err("success on a step that does not end the episode".into());
    }
    if info.reward_terms.len() != env.agent_ids().len() {
        return Err("one reward term per agent expected".into());
    }
    if let Some(m) = env.sim() {
        check_state(m.state(), m.config())?;
    }
    Ok(())
}

/// Physical invariants of a state.
pub fn check_state(st: &MatchState, cfg: &SimConfig) -> Result<(), String> {
    if st.has_non_finite() {
        return Err("non-finite state".into());
    }
    let b = st.ball.pos;
    let bmax = cfg.ball.speed_max * (1.0 + cfg.ball.rand) + 1e-9;
    // HFO's out-of-bounds test looks at the previous cycle's ball (`hfo_referee::analyse`), so
    // the terminal state may have the ball two moves past a line: the margin is the larger of
    // rcssserver's 5 m and two maximal ball moves (found by the 10^8-step run: 57.54 m).
    let margin = MARGIN.max(2.0 * bmax);
    // Once the run is finished (HFO_FINISHED) no referee ends or resets anything: the hidden
    // cycles of the last terminal step may carry the ball on (the real server is down by then).
    if (b.x.abs() > HALF_LENGTH + margin || b.y.abs() > HALF_WIDTH + margin) && !st.referee.finished
    {
        let r = &st.referee;
        return Err(format!(
            "ball at {b:?} (vel {:?}), beyond the field plus {margin} m; cycle {}, trial start {}, prev ball {:?}, over_time {:?}, finished {}",
            st.ball.vel, st.time, r.trial_start, r.prev_ball, r.over_time, r.finished
        ));
    }
    let bspeed = st.ball.vel.length() / cfg.ball.decay;
    if bspeed > bmax {
        return Err(format!("ball speed {bspeed} > {bmax}"));
    }
    let since = st.time.saturating_sub(st.referee.trial_start) as f64 + 1.0;
    for p in &st.players {
        let Some(ty) = cfg.player_types.get(p.player_type) else {
            return Err(format!("{:?}: no player type {}", p.id, p.player_type));
        };
        let vmax = ty.player_speed_max * (1.0 + cfg.player.player_rand) + 1e-9;
        let speed = p.vel.length() / ty.player_decay;
        if speed > vmax {
            return Err(format!("{:?}: speed {speed} > {vmax}", p.id));
        }
        let reach = MARGIN + vmax * since;
        if p.pos.x.abs() > HALF_LENGTH + reach || p.pos.y.abs() > HALF_WIDTH + reach {
            return Err(format!(
                "{:?} at {:?}: beyond the field plus {reach} m ({since} cycles into the trial)",
                p.id, p.pos
            ));
        }
        let checks = [
            ("stamina", p.stamina, 0.0, cfg.stamina.stamina_max),
            ("effort", p.effort, ty.effort_min, ty.effort_max),
            ("recovery", p.recovery, cfg.stamina.recover_min, 1.0),
            ("capacity", p.capacity, 0.0, cfg.stamina.stamina_capacity),
        ];
        for (name, v, lo, hi) in checks {
            if !(lo..=hi).contains(&v) {
                return Err(format!("{:?}: {name} {v} outside [{lo}, {hi}]", p.id));
            }
        }
        if !(-std::f64::consts::PI..=std::f64::consts::PI).contains(&p.body) {
            return Err(format!("{:?}: body {} not normalised", p.id, p.body));
        }
    }
    Ok(())
}

/// Whether an error is one the API documents for what the fuzzer sends.
fn expected_error(e: &EnvError) -> bool {
    matches!(
        e,
        EnvError::Action(_) | EnvError::NeedsReset | EnvError::Finished
    )
}

/// The envs a case drives.
enum Target {
    One(Box<Env>),
    Many(Box<VecEnv>),
}

/// Runs case `case`. With `replay = Some(window)` it stops after the window and returns its
/// hashes; otherwise it returns the window and hashes of its own determinism check, if drawn.
fn run_case(
    cfg: &FuzzConfig,
    case: u64,
    tally: &mut Tally,
    replay: Option<(u64, u64)>,
) -> Option<Window> {
    let mut rng = Seed(case_seed(cfg.seed, case)).stream(Stream::Policy, 0);
    let task = random_task(&mut rng);
    let vec = rng.bernoulli(0.3);
    let (n, threads) = (1 + rng.below(5) as usize, 1 + rng.below(3) as usize);
    let calls = 20 + rng.below(cfg.max_case_calls.max(21) - 20);
    let check_det = rng.below(DETERMINISM_EVERY) == 0;
    // Drawn in a replay too, so that the case's later draws are the same.
    let drawn = check_det.then(|| {
        let a = rng.below(calls);
        (a, (a + 1 + rng.below(200)).min(calls))
    });
    let window = replay.or(drawn);
    let root = rng.next_u64();
    let mut target = match if vec {
        VecEnv::new(&task, n, threads).map(|v| Target::Many(Box::new(v)))
    } else {
        Env::new(task.clone()).map(|e| Target::One(Box::new(e)))
    } {
        Ok(t) => t,
        Err(e) => {
            tally.rejected = true;
            if !matches!(e, EnvError::InvalidTask(_) | EnvError::Sim(_)) {
                tally
                    .violations
                    .push((0, format!("building the env: unexpected error {e}")));
            }
            return None;
        }
    };
    tally.vec_env = vec;
    let (agents, spec) = match &target {
        Target::One(e) => (e.agent_ids().len(), e.observation_spec()),
        Target::Many(v) => (v.env(0).agent_ids().len(), v.env(0).observation_spec()),
    };
    let mut hashes = Vec::new();
    let mut actions = Vec::new();
    let mut started = false;
    // The probability of a non-finite parameter is 3/24 per parameter: make some cases clean so
    // that long episodes (and their endings) happen too.
    let clean_share = rng.below(3);
    for call in 0..calls {
        tally.current = call;
        if let Some((_, to)) = replay
            && call >= to
        {
            break;
        }
        let in_window = window.is_some_and(|(a, b)| (a..b).contains(&call));
        let what = rng.below(1000);
        if !started || what < 3 {
            // reset(Some(seed)) on the first call, else rarely.
            let seed = Some(root ^ call);
            tally.resets += 1;
            let r = match &mut target {
                Target::One(e) => e.reset(seed).map(|(o, _)| o.len()),
                Target::Many(v) => v.reset(seed).map(|o| o.len()),
            };
            match r {
                Ok(_) => started = true,
                Err(e) => tally.violations.push((call, format!("reset(Some): {e}"))),
            }
            if in_window {
                hashes.push(hash_target(&target, None));
            }
            continue;
        }
        if what < 10 {
            tally.resets += 1;
            let r = match &mut target {
                Target::One(e) => e.reset(None).map(|_| ()),
                Target::Many(v) => v.reset(None).map(|_| ()),
            };
            match r {
                Ok(()) => {}
                Err(EnvError::Finished) => tally.typed_errors += 1,
                Err(e) => tally.violations.push((call, format!("reset(None): {e}"))),
            }
            if in_window {
                hashes.push(hash_target(&target, None));
            }
            continue;
        }
        let envs = match &target {
            Target::One(_) => 1,
            Target::Many(v) => v.len(),
        };
        actions.clear();
        for _ in 0..envs * agents {
            let a = if clean_share == 0 {
                loop {
                    let a = random_action(&mut rng);
                    if a.validate().is_ok() {
                        break a;
                    }
                }
            } else {
                random_action(&mut rng)
            };
            actions.push(a);
        }
        tally.step_calls += 1;
        let mut step_hash = None;
        match &mut target {
            Target::One(env) => {
                let r = env.step(&actions);
                match r {
                    Ok(s) => {
                        tally.steps += 1;
                        let (obs, rew, term, trunc) = (
                            s.obs.to_vec(),
                            s.rewards.to_vec(),
                            s.terminated,
                            s.truncated,
                        );
                        let info = s.info.clone();
                        if in_window {
                            step_hash = Some(hash_step(&obs, &rew, term, trunc, &info, None));
                        }
                        tally.episodes += (term || trunc) as u64;
                        if let Err(v) = check_step(env, &spec, &obs, &rew, term, trunc, &info) {
                            tally.violations.push((call, v));
                        }
                    }
                    Err(e) if expected_error(&e) => {
                        tally.typed_errors += 1;
                        if matches!(e, EnvError::NeedsReset | EnvError::Finished) {
                            let r = if matches!(e, EnvError::Finished) {
                                env.reset(Some(root ^ call)).map(|_| ())
                            } else {
                                env.reset(None).map(|_| ())
                            };
                            tally.resets += 1;
                            match r {
                                Ok(()) => {}
                                Err(EnvError::Finished) => {
                                    if let Err(e) = env.reset(Some(root ^ call)) {
                                        tally.violations.push((call, format!("reset: {e}")));
                                    }
                                }
                                Err(e) => tally.violations.push((call, format!("reset: {e}"))),
                            }
                        }
                    }
                    Err(e) => tally.violations.push((call, format!("step: {e}"))),
                }
            }
            Target::Many(v) => {
                let r = v.step(&actions);
                let stepped = match r {
                    Ok(()) => {
                        tally.steps += v.len() as u64;
                        for i in 0..v.len() {
                            tally.episodes += (v.terminated()[i] || v.truncated()[i]) as u64;
                        }
                        true
                    }
                    Err(e) if expected_error(&e) => {
                        tally.typed_errors += 1;
                        // An env refused its action (the others stepped, the refusing one kept
                        // its outputs) or needs a reset / finished its run.
                        if matches!(e, EnvError::NeedsReset | EnvError::Finished) {
                            tally.resets += 1;
                            if let Err(e) = v.reset(Some(root ^ call)) {
                                tally.violations.push((call, format!("reset: {e}")));
                            }
                        }
                        matches!(e, EnvError::Action(_))
                    }
                    Err(e) => {
                        tally.violations.push((call, format!("step: {e}")));
                        false
                    }
                };
                if stepped {
                    let ope = v.obs_per_env();
                    for i in 0..v.len() {
                        let r = check_step(
                            v.env(i),
                            &spec,
                            &v.obs()[i * ope..(i + 1) * ope],
                            &v.rewards()[i * agents..(i + 1) * agents],
                            v.terminated()[i],
                            v.truncated()[i],
                            &v.infos()[i],
                        );
                        if let Err(e) = r {
                            tally.violations.push((call, format!("env {i}: {e}")));
                        }
                    }
                }
            }
        }
        if in_window {
            hashes.push(hash_target(&target, step_hash));
        }
    }
    window.map(|w| (w, hashes))
}

/// Hash of a call's outcome: the last step's outputs (`step`, for an `Env`), every env's flat
/// outputs (a `VecEnv`) and the full states.
fn hash_target(t: &Target, step: Option<u64>) -> u64 {
    let mut h = Hasher::new();
    h.u64(step.unwrap_or(0));
    match t {
        Target::One(e) => {
            if let Some(st) = e.state() {
                h.state(st);
            }
        }
        Target::Many(v) => {
            let ope = v.obs_per_env();
            let a = v.rewards().len() / v.len().max(1);
            for i in 0..v.len() {
                h.u64(hash_step(
                    &v.obs()[i * ope..(i + 1) * ope],
                    &v.rewards()[i * a..(i + 1) * a],
                    v.terminated()[i],
                    v.truncated()[i],
                    &v.infos()[i],
                    v.env(i).state(),
                ));
            }
        }
    }
    h.0
}
