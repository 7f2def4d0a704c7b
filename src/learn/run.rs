//! What every trainer's run shares: the error type, the metrics row, the 100-episode window, the
//! periodic-evaluation schedule, the metrics files and the checkpoint rule after each row.
//!
//! # How it works
//! The three trainers ([`train`](crate::learn::train) for the PPO family,
//! [`offpolicy`](crate::learn::offpolicy) for the DQN family and P-DQN,
//! [`ac::trainer`](crate::learn::ac::trainer) for DDPG / TD3 / SAC / PA-DDPG) differ in how they
//! collect experience and update, and agree on what a run writes:
//! - one [`Metrics`] row per logging point into `metrics.csv` and `metrics.jsonl`
//!   ([`MetricsFiles`], one write per row, so a killed run leaves at most one half row);
//! - the training return, success rate and length over the last 100 finished episodes
//!   ([`EpisodeWindow`]);
//! - after each row ([`RunCheckpoints::after_row`]): `best.json` when the window (≥ 50 episodes) beats the best
//!   success rate so far, then `progress` sees the row, then `latest.json` when it is due or
//!   `progress` stops the run;
//! - the loop itself (`run_rows`, for the trainers that advance in rows, [`RowTrainer`]) and
//!   the final `latest.json` with the run's summary ([`RunSummary`]);
//! - optionally, every `eval_every` env steps, a periodic evaluation seeded
//!   `seed + 1_000_003 · k` for the k-th multiple ([`EvalSchedule`]); it touches no training RNG,
//!   so a run trains the same networks with or without it.

use std::collections::VecDeque;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::agents::{EvalReport, Policy, evaluate};
use crate::hfo::{Env, EnvError, TaskConfig, VecEnv};
use crate::learn::Config;
use crate::learn::checkpoint::CheckpointError;

/// Learner errors.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// Environment failure.
    #[error("environment: {0}")]
    Env(#[from] EnvError),
    /// Checkpoint failure.
    #[error("{0}")]
    Checkpoint(#[from] CheckpointError),
    /// Output files.
    #[error("{path}: {err}")]
    Io {
        /// Path.
        path: String,
        /// Cause.
        err: std::io::Error,
    },
    /// Invalid configuration or task/algorithm mismatch.
    #[error("invalid configuration: {0}")]
    Config(String),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, LearnError>;

/// One row of `metrics.csv` / `metrics.jsonl` (one per update). Missing fields read as 0, so rows
/// written before a column existed still load.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Metrics {
    /// Updates done.
    pub update: u64,
    /// Env steps done.
    pub steps: u64,
    /// Episodes finished so far.
    pub episodes: u64,
    /// Mean return of the last (up to) 100 episodes.
    pub ep_return: f64,
    /// Success rate of the last (up to) 100 episodes.
    pub success_rate: f64,
    /// Mean length of the last (up to) 100 episodes.
    pub ep_len: f64,
    /// Mean policy loss.
    pub policy_loss: f64,
    /// Mean value loss.
    pub value_loss: f64,
    /// Mean Q^d loss (HA-PPO).
    pub qd_loss: f64,
    /// Mean entropy (discrete + chosen parameters).
    pub entropy: f64,
    /// Mean approximate KL of the joint ratio ((r − 1) − ln r).
    pub approx_kl: f64,
    /// Fraction of samples with |r − 1| > ε.
    pub clip_frac: f64,
    /// Mean global gradient norm before clipping.
    pub grad_norm: f64,
    /// Learning rate of this update.
    pub lr: f64,
    /// Env steps per second, end to end, over the run so far.
    pub steps_per_sec: f64,
    /// Wall seconds since the start.
    pub secs: f64,
    /// Seconds of this update's rollout (env steps + acting).
    pub rollout_secs: f64,
    /// Seconds of this update's optimisation (GAE + epochs).
    pub learn_secs: f64,
    /// Mean approximate KL of the discrete policy's ratio r^d.
    pub kl_d: f64,
    /// Mean approximate KL of the parameter policy's ratio r^c.
    pub kl_c: f64,
    /// Fraction of samples whose policy loss has a non-zero gradient for π^d.
    pub active_d: f64,
    /// Fraction of samples whose policy loss has a non-zero gradient for π^c.
    pub active_c: f64,
    /// Mean cosine between consecutive minibatch gradients of π^d's network (before clipping
    /// and L2): near 0 or below means the steps cancel under Adam's momentum.
    pub cos_d: f64,
    /// The same for π^c's network.
    pub cos_c: f64,
    /// Periodic evaluation (`eval_every`), on the updates that ran one: success rate of
    /// `periodic_eval_episodes` episodes of the stochastic policy (empty elsewhere).
    pub eval_success: Option<f64>,
    /// Its mean steps to goal over the successful episodes.
    pub eval_steps_to_goal: Option<f64>,
    /// The same evaluation of the greedy policy (mode of both distributions).
    pub eval_greedy_success: Option<f64>,
    /// Its mean steps to goal.
    pub eval_greedy_steps_to_goal: Option<f64>,
    /// Wall seconds spent in periodic evaluations so far (not counted in `steps_per_sec`).
    pub eval_secs: f64,
    /// Seconds of this update's gradient shards (the part of `learn_secs` that `threads` splits).
    pub shard_secs: f64,
    /// Off-policy: ε of the exploration at this row (1 during the warm-up).
    pub epsilon: f64,
    /// Off-policy: mean Q(s, a) of the stored actions over this row's minibatches.
    pub q_mean: f64,
    /// Off-policy: mean TD target over this row's minibatches.
    pub target_mean: f64,
    /// Off-policy periodic evaluation: mean max_a Q over the states of the greedy episodes
    /// (Q-value tracking).
    pub eval_max_q: Option<f64>,
    /// Off-policy periodic evaluation: mean discounted return collected from those states (what
    /// `eval_max_q` estimates; the gap is the overestimation bias).
    pub eval_disc_return: Option<f64>,
}

impl Metrics {
    /// CSV header.
    pub const CSV_HEADER: &'static str = "update,steps,episodes,ep_return,success_rate,ep_len,policy_loss,value_loss,qd_loss,entropy,approx_kl,clip_frac,grad_norm,lr,steps_per_sec,secs,rollout_secs,learn_secs,kl_d,kl_c,active_d,active_c,cos_d,cos_c,eval_success,eval_steps_to_goal,eval_greedy_success,eval_greedy_steps_to_goal,eval_secs,shard_secs,epsilon,q_mean,target_mean,eval_max_q,eval_disc_return";

    /// Records a periodic evaluation: `sto` of the stochastic (or ε-greedy) policy, `gre` of the
    /// greedy one.
    pub fn set_eval(&mut self, sto: &EvalReport, gre: &EvalReport) {
        self.eval_success = Some(sto.success_rate);
        self.eval_steps_to_goal = Some(sto.avg_steps_to_goal);
        self.eval_greedy_success = Some(gre.success_rate);
        self.eval_greedy_steps_to_goal = Some(gre.avg_steps_to_goal);
    }

    /// One CSV row (an update without a periodic evaluation leaves its `eval_*` fields empty).
    pub fn csv(&self) -> String {
        let o = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.update,
            self.steps,
            self.episodes,
            self.ep_return,
            self.success_rate,
            self.ep_len,
            self.policy_loss,
            self.value_loss,
            self.qd_loss,
            self.entropy,
            self.approx_kl,
            self.clip_frac,
            self.grad_norm,
            self.lr,
            self.steps_per_sec,
            self.secs,
            self.rollout_secs,
            self.learn_secs,
            self.kl_d,
            self.kl_c,
            self.active_d,
            self.active_c,
            self.cos_d,
            self.cos_c,
            o(self.eval_success),
            o(self.eval_steps_to_goal),
            o(self.eval_greedy_success),
            o(self.eval_greedy_steps_to_goal),
            self.eval_secs,
            self.shard_secs,
            self.epsilon,
            self.q_mean,
            self.target_mean,
            o(self.eval_max_q),
            o(self.eval_disc_return)
        )
    }
}

/// The `LearnError::Io` of a failed file operation on `path`.
pub(crate) fn io_err(path: &Path) -> impl Fn(std::io::Error) -> LearnError + '_ {
    move |err| LearnError::Io {
        path: path.display().to_string(),
        err,
    }
}

/// An error unless the task has exactly one learning agent (every learner controls one).
pub(crate) fn one_learning_agent(task: &str, agents: usize) -> Result<()> {
    if agents == 1 {
        return Ok(());
    }
    Err(LearnError::Config(format!(
        "task `{task}` has {agents} learning agents; the learners control exactly one"
    )))
}

/// Evaluates `policy` (a checkpoint's agent, which reads `obs_dim` observations) on `task` with
/// [`crate::agents::evaluate`]; an error unless the task has one learning agent of that width.
pub(crate) fn evaluate_checkpoint(
    task: &TaskConfig,
    obs_dim: usize,
    policy: &mut dyn Policy,
    name: &str,
    episodes: u64,
    seed: u64,
    progress: impl FnMut(u64),
) -> Result<EvalReport> {
    let mut env = Env::new(task.clone())?;
    let (agents, width) = (env.agent_ids().len(), env.obs_dim());
    if obs_dim != width || agents != 1 {
        return Err(LearnError::Config(format!(
            "checkpoint observation width {obs_dim} (one agent) does not match task `{}` ({agents} agent(s) of width {width}): evaluate with the --obs set it was trained on",
            task.name
        )));
    }
    Ok(evaluate(&mut env, policy, name, episodes, seed, progress)?)
}

/// Creates run directory `out` with the run's `config.toml` and `task.toml`.
pub(crate) fn start_run_dir(out: &Path, config: &impl Serialize, task: &TaskConfig) -> Result<()> {
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let text = toml::to_string(config).map_err(|e| LearnError::Config(e.to_string()))?;
    write_file(&out.join("config.toml"), &text)?;
    write_file(&out.join("task.toml"), &task.to_toml())
}

/// Writes `text` to `path`, naming the file in the error.
pub(crate) fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(io_err(path))
}

/// The last (up to) 100 finished episodes: (return, success, length).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpisodeWindow(VecDeque<(f64, bool, u64)>);

impl EpisodeWindow {
    /// Episodes the window holds at most.
    pub const LEN: usize = 100;

    /// A window holding `episodes` (oldest first; only the last [`EpisodeWindow::LEN`] are kept).
    pub fn from_episodes(episodes: impl IntoIterator<Item = (f64, bool, u64)>) -> EpisodeWindow {
        let mut w = EpisodeWindow::default();
        for (ret, success, len) in episodes {
            w.push(ret, success, len);
        }
        w
    }

    /// Records a finished episode, dropping the oldest beyond [`EpisodeWindow::LEN`].
    pub fn push(&mut self, ret: f64, success: bool, len: u64) {
        self.0.push_back((ret, success, len));
        if self.0.len() > Self::LEN {
            self.0.pop_front();
        }
    }

    /// Episodes in the window.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// True before the first finished episode.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The episodes, oldest first.
    pub fn episodes(&self) -> impl Iterator<Item = (f64, bool, u64)> + '_ {
        self.0.iter().copied()
    }

    /// Fills `m`'s mean return, success rate and mean length over the window (0 when empty).
    pub fn fill(&self, m: &mut Metrics) {
        let n = self.0.len().max(1) as f64;
        m.ep_return = self.0.iter().map(|e| e.0).sum::<f64>() / n;
        m.success_rate = self.0.iter().filter(|e| e.1).count() as f64 / n;
        m.ep_len = self.0.iter().map(|e| e.2 as f64).sum::<f64>() / n;
    }
}

/// The episodes in progress in each of a trainer's envs (return and length so far) and the
/// window of the finished ones.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EnvEpisodes {
    /// Return so far of each env's episode.
    pub ret: Vec<f64>,
    /// Steps so far of each env's episode.
    pub len: Vec<u64>,
    /// The last (up to) 100 finished episodes.
    pub window: EpisodeWindow,
}

impl EnvEpisodes {
    /// `envs` fresh episodes and an empty window.
    pub fn new(envs: usize) -> EnvEpisodes {
        EnvEpisodes {
            ret: vec![0.0; envs],
            len: vec![0; envs],
            window: EpisodeWindow::default(),
        }
    }

    /// Adds env `e`'s step reward `r`; when the step ended the episode (`done`), moves it into
    /// the window and returns true.
    pub fn step(&mut self, e: usize, r: f32, done: bool, success: bool) -> bool {
        self.ret[e] += r as f64;
        self.len[e] += 1;
        if done {
            self.window.push(self.ret[e], success, self.len[e]);
            self.ret[e] = 0.0;
            self.len[e] = 0;
        }
        done
    }
}

/// A trainer's clock: the wall time since it was built, the env step it started at (a resumed run
/// measures its speed from there and continues its evaluation schedule) and the periodic
/// evaluations ([`EvalSchedule`]), whose time the speed leaves out.
#[derive(Clone, Debug)]
pub(crate) struct RunClock {
    t0: Instant,
    steps_at_start: u64,
    evals: EvalSchedule,
}

impl RunClock {
    /// Starts now, at env step `steps_at_start`.
    pub(crate) fn new(steps_at_start: u64) -> RunClock {
        RunClock {
            t0: Instant::now(),
            steps_at_start,
            evals: EvalSchedule::default(),
        }
    }

    /// Wall seconds since the start.
    pub(crate) fn secs(&self) -> f64 {
        self.t0.elapsed().as_secs_f64()
    }

    /// Wall seconds spent in periodic evaluations so far.
    pub(crate) fn eval_secs(&self) -> f64 {
        self.evals.secs()
    }

    /// Env steps per second from the start to env step `steps` at `secs`, evaluations left out.
    pub(crate) fn steps_per_sec(&self, steps: u64, secs: f64) -> f64 {
        (steps - self.steps_at_start) as f64 / (secs - self.evals.secs()).max(1e-9)
    }

    /// [`EvalSchedule::due`] from where this trainer started.
    pub(crate) fn eval_due(&mut self, cfg: &Config, steps: u64) -> Option<DueEval> {
        self.evals.due(cfg, self.steps_at_start, steps)
    }

    /// [`EvalSchedule::done`].
    pub(crate) fn eval_done(&mut self, cfg: &Config, steps: u64, e: DueEval) {
        self.evals.done(cfg, steps, e);
    }
}

/// The trainer's envs for an agent whose observations are `obs_dim` wide: `num_envs` copies of
/// `task` on `max(env_threads, threads)` threads; an error when the task's observations have
/// another width (`whose` names the agent's side in the message: "agent", "checkpoint").
pub(crate) fn training_envs(
    cfg: &Config,
    task: &TaskConfig,
    obs_dim: usize,
    whose: &str,
) -> Result<VecEnv> {
    let venv = VecEnv::new(task, cfg.num_envs, cfg.env_threads.max(cfg.threads))?;
    if venv.obs_per_env() != obs_dim {
        return Err(LearnError::Config(format!(
            "{whose} observation width {obs_dim} does not match task `{}` ({})",
            task.name,
            venv.obs_per_env()
        )));
    }
    Ok(venv)
}

/// When the periodic evaluations (`eval_every` env steps; none when 0) fall due: on the first
/// row at or past each multiple of `eval_every` after the step the trainer started at (a resumed
/// run continues the schedule), and the wall time they took.
#[derive(Clone, Debug, Default)]
pub struct EvalSchedule {
    next: u64,
    secs: f64,
}

/// An evaluation [`EvalSchedule::due`] says is due: its seed and episode count, and when it
/// started (for [`EvalSchedule::done`]).
#[derive(Clone, Copy, Debug)]
pub struct DueEval {
    /// `seed + 1_000_003 · k` for the k-th multiple of `eval_every`.
    pub seed: u64,
    /// `periodic_eval_episodes`.
    pub episodes: u64,
    started: Instant,
}

impl EvalSchedule {
    /// The evaluation due at env step `steps`, or `None`. Call [`EvalSchedule::done`] after
    /// running it.
    pub fn due(&mut self, cfg: &Config, steps_at_start: u64, steps: u64) -> Option<DueEval> {
        let every = cfg.eval_every;
        if every == 0 {
            return None;
        }
        if self.next == 0 {
            // The first multiple past where this trainer started.
            self.next = (steps_at_start / every + 1) * every;
        }
        if steps < self.next {
            return None;
        }
        Some(DueEval {
            seed: cfg
                .seed
                .wrapping_add(1_000_003u64.wrapping_mul(steps / every)),
            episodes: cfg.periodic_eval_episodes,
            started: Instant::now(),
        })
    }

    /// Records evaluation `e`, run at env step `steps`: the next one is due at the next multiple
    /// of `eval_every`.
    pub fn done(&mut self, cfg: &Config, steps: u64, e: DueEval) {
        let every = cfg.eval_every.max(1);
        self.next = (steps / every + 1) * every;
        self.secs += e.started.elapsed().as_secs_f64();
    }

    /// Wall seconds spent in evaluations so far.
    pub fn secs(&self) -> f64 {
        self.secs
    }
}

/// A run's `metrics.csv` and `metrics.jsonl`, open for appending rows.
#[derive(Debug)]
pub struct MetricsFiles {
    csv_path: PathBuf,
    jsonl_path: PathBuf,
    csv: std::fs::File,
    jsonl: std::fs::File,
}

impl MetricsFiles {
    /// The paths of the two files in run directory `out`.
    pub fn paths(out: &Path) -> (PathBuf, PathBuf) {
        (out.join("metrics.csv"), out.join("metrics.jsonl"))
    }

    /// Opens both files in `out` for appending: created (the CSV with its header) unless `append`,
    /// when the existing rows are kept.
    pub fn create(out: &Path, append: bool) -> Result<MetricsFiles> {
        let (csv_path, jsonl_path) = MetricsFiles::paths(out);
        if !append {
            write_file(&csv_path, &format!("{}\n", Metrics::CSV_HEADER))?;
            write_file(&jsonl_path, "")?;
        }
        MetricsFiles::append(csv_path, jsonl_path)
    }

    /// Opens two existing (or creates two empty) files for appending.
    pub fn append(csv_path: PathBuf, jsonl_path: PathBuf) -> Result<MetricsFiles> {
        let open = |p: &Path| {
            std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(p)
                .map_err(io_err(p))
        };
        Ok(MetricsFiles {
            csv: open(&csv_path)?,
            jsonl: open(&jsonl_path)?,
            csv_path,
            jsonl_path,
        })
    }

    /// Appends `m` to both files, one write each.
    pub fn write(&mut self, m: &Metrics) -> Result<()> {
        let row = format!("{}\n", m.csv());
        self.csv
            .write_all(row.as_bytes())
            .map_err(io_err(&self.csv_path))?;
        let line = serde_json::to_string(m).map_err(|e| LearnError::Config(e.to_string()))?;
        self.jsonl
            .write_all(format!("{line}\n").as_bytes())
            .map_err(io_err(&self.jsonl_path))
    }
}

/// A run's `best.json` and `latest.json` and the rule that writes them after each metrics row.
#[derive(Clone, Debug)]
pub struct RunCheckpoints {
    /// `best.json`.
    pub best: PathBuf,
    /// `latest.json`.
    pub latest: PathBuf,
    /// The best window success rate saved to `best.json` so far (−1: none yet).
    pub best_rate: f64,
}

impl RunCheckpoints {
    /// The two files in run directory `out`, with the best rate so far.
    pub fn new(out: &Path, best_rate: f64) -> RunCheckpoints {
        RunCheckpoints {
            best: out.join("best.json"),
            latest: out.join("latest.json"),
            best_rate,
        }
    }

    /// After metrics row `m` (see the module doc): `save(best.json, new best rate)` when the
    /// window of `window_len` (≥ 50) episodes beats the best rate, then `progress(m)`, then
    /// `save(latest.json, best rate)` when `latest_due` or `progress` returned false. Returns
    /// whether to keep going.
    pub fn after_row(
        &mut self,
        m: &Metrics,
        window_len: usize,
        latest_due: bool,
        progress: &mut impl FnMut(&Metrics) -> bool,
        mut save: impl FnMut(&Path, f64) -> Result<()>,
    ) -> Result<bool> {
        if window_len >= 50 && m.success_rate > self.best_rate {
            self.best_rate = m.success_rate;
            save(&self.best, self.best_rate)?;
        }
        let keep_going = progress(m);
        if latest_due || !keep_going {
            save(&self.latest, self.best_rate)?;
        }
        Ok(keep_going)
    }
}

/// A trainer that advances one metrics row at a time: the PPO family's
/// [`Trainer`](crate::learn::train::Trainer) (a row per update) and the off-policy
/// [`OffTrainer`](crate::learn::offpolicy::OffTrainer) (a row per `off.log_every` env steps).
/// [`train`](crate::learn::train::train) and [`train_off`](crate::learn::offpolicy::train_off)
/// drive one to its budget (with `run_rows`).
pub trait RowTrainer {
    /// True when the step budget is spent.
    fn done(&self) -> bool;
    /// Trains up to the next metrics row and returns it.
    fn iterate(&mut self) -> Result<Metrics>;
    /// After the row just made: the episodes in the metrics window (up to 100), and whether
    /// `latest.json` is due (every `checkpoint_every` rows).
    fn after_row(&self) -> (usize, bool);
    /// Writes the checkpoint of the current state to `path`; `best_rate` is the best window
    /// success rate saved so far (which a checkpoint may keep for a resume).
    fn save(&mut self, path: &Path, best_rate: f64) -> Result<()>;
}

/// Rows of `t` until it is done or `progress` stops it: each row goes to `files`, then through
/// [`RunCheckpoints::after_row`]. Returns the last row (the default one when `t` was already
/// done) and whether `progress` stopped the run.
pub(crate) fn run_rows(
    t: &mut impl RowTrainer,
    files: &mut MetricsFiles,
    checkpoints: &mut RunCheckpoints,
    progress: &mut impl FnMut(&Metrics) -> bool,
) -> Result<(Metrics, bool)> {
    let mut last = Metrics::default();
    while !t.done() {
        last = t.iterate()?;
        files.write(&last)?;
        let (window_len, latest_due) = t.after_row();
        let keep_going =
            checkpoints.after_row(&last, window_len, latest_due, progress, |p, r| t.save(p, r))?;
        if !keep_going {
            return Ok((last, true));
        }
    }
    Ok((last, false))
}

/// Where a run put its files, for a trainer whose checkpoint is a `C`.
#[derive(Clone, Debug)]
pub struct RunSummary<C> {
    /// Output directory.
    pub out: PathBuf,
    /// Metrics of the last row.
    pub last: Metrics,
    /// The final checkpoint (also written to `latest.json`).
    pub checkpoint: C,
    /// The run was stopped by `progress` before its budget (resume from `latest.json`).
    pub stopped: bool,
}

impl<C> RunSummary<C> {
    /// The end of a run into `out`: `checkpoint` written to `checkpoints.latest` with `save`,
    /// and the summary.
    pub(crate) fn finish(
        out: &Path,
        checkpoints: &RunCheckpoints,
        last: Metrics,
        stopped: bool,
        checkpoint: C,
        save: impl FnOnce(&C, &Path) -> std::result::Result<(), CheckpointError>,
    ) -> Result<RunSummary<C>> {
        save(&checkpoint, &checkpoints.latest)?;
        Ok(RunSummary {
            out: out.to_path_buf(),
            last,
            checkpoint,
            stopped,
        })
    }
}
