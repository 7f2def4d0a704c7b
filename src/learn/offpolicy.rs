//! The off-policy trainer: the replay-buffer loop shared by the DQN family ([`dqn`](crate::learn::dqn)) and
//! P-DQN / MP-DQN ([`pdqn`](crate::learn::pdqn)), its checkpoints, and the trained agent as a policy.
//!
//! # How it works
//! A run ([`train_off`]) steps a [`VecEnv`] of `num_envs` envs one vector step at a time until
//! `total_steps` env steps are spent:
//! 1. **Act.** For the first `off.learning_starts` env steps every action is uniformly random
//!    (the warm-up); afterwards the learner acts ε-greedily with ε from the linear schedule
//!    `off.eps_start → off.eps_end` over `off.eps_steps` env steps ([`explore`](crate::learn::explore)).
//! 2. **Store.** Each env's step goes through its own n-step accumulator into the replay buffer
//!    ([`replay`](crate::learn::replay)): a terminal step stores discount 0, a time-limit cut bootstraps from the final
//!    observation (`info.final_obs`).
//! 3. **Learn.** After the warm-up, one gradient update per `off.train_freq` env steps on a
//!    uniform minibatch of `off.batch_size` ([`DqnAgent::update`],
//!    [`PdqnAgent::update`]); target networks by hard sync or Polyak ([`target`](crate::learn::target)).
//! 4. **Log.** Every `off.log_every` env steps one [`Metrics`] row (the PPO family's columns:
//!    the TD loss is `value_loss`, the parameter network's loss `policy_loss`; plus ε, the mean
//!    Q(s, a) and TD target of the minibatches); every `eval_every` env steps a greedy and an
//!    ε = `off.eps_end` evaluation, whose greedy episodes also give the **Q-value tracking**
//!    columns: the mean max_a Q over the visited states (`eval_max_q`) beside the mean
//!    discounted return actually collected from them (`eval_disc_return`); their gap is the
//!    overestimation bias van Hasselt et al. plot. At the end, `saliency.csv`: the mean
//!    |∂ max_a Q / ∂ input| per observation feature over up to `off.saliency_states` replayed
//!    states.
//!
//! The checkpoint ([`OffCheckpoint`], `latest.json` / `best.json`) holds the config, the task,
//! the networks with their optimisers and the trainer's position; the replay buffer is not saved,
//! so a resumed run refills it (`learning_starts` more env steps of the current ε-greedy policy)
//! before it updates again. Every draw comes from the run's seed through named streams, so a
//! run is bit-reproducible for a given seed.
//!
//! Observations are used as the env gives them (HFO's features are already in [−1, 1]);
//! `norm_obs` is a PPO-family setting.

use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::agents::{Controls, EvalReport, Policy, PolicyInput, rollout};
use crate::hfo::spec::ActionSpec;
use crate::hfo::{Action, Env, TaskConfig, VecEnv};
use crate::learn::checkpoint::{CheckpointError, layers_consistent, read_checkpoint, save_json};
use crate::learn::dqn::DqnAgent;
use crate::learn::explore::LinearSchedule;
use crate::learn::pdqn::PdqnAgent;
use crate::learn::replay::{NStep, ReplayBuffer, Sample};
use crate::learn::run::{
    EnvEpisodes, LearnError, Metrics, MetricsFiles, Result, RowTrainer, RunCheckpoints, RunClock,
    RunSummary, evaluate_checkpoint, one_learning_agent, run_rows, start_run_dir, training_envs,
    write_file,
};
use crate::learn::td::{UpdateParams, UpdateStats};
use crate::learn::{ActionSpace, Algo, Config};
use crate::seed::{Rng, Seed, Stream};

/// Format version of [`OffCheckpoint`].
pub const OFF_VERSION: u32 = 1;

/// HFO's high-level offense actions for a task's learning agent `unum`: MOVE, SHOOT, DRIBBLE,
/// NOOP, then PASS to each offense teammate by uniform number (ascending), the table of HFO's
/// `hfo.py` high-level action set as the Python bindings' `discrete` space builds it.
pub fn high_level_actions(task: &TaskConfig, unum: u8) -> (Vec<Action>, Vec<String>) {
    // HFO's offense uniform numbers in the order players are added.
    let order: [u8; 10] = [11, 7, 8, 9, 10, 6, 3, 2, 4, 5];
    let n_off = (task.offense_agents + task.offense_npcs).min(order.len());
    let mut acts = vec![Action::Move, Action::Shoot, Action::Dribble, Action::NoOp];
    let mut names: Vec<String> = ["MOVE", "SHOOT", "DRIBBLE", "NOOP"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut mates: Vec<u8> = order[..n_off]
        .iter()
        .copied()
        .filter(|&u| u != unum)
        .collect();
    mates.sort_unstable();
    for u in mates {
        acts.push(Action::Pass { unum: u as f64 });
        names.push(format!("PASS({u})"));
    }
    (acts, names)
}

/// How the learner's action indices become env actions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActionTable {
    /// A fixed list of discrete actions (HFO's high-level actions).
    Discrete {
        /// The actions.
        actions: Vec<Action>,
        /// Their names.
        names: Vec<String>,
    },
    /// A parameterized space: choice k with unit parameters ([`ActionSpec::decode_unit`]).
    Param(ActionSpec),
}

/// The learner of an off-policy run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OffModel {
    /// DQN, Double, Dueling, D3QN.
    Dqn(DqnAgent),
    /// P-DQN, MP-DQN.
    Pdqn(PdqnAgent),
}

/// An off-policy agent: its learner and its action table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OffAgent {
    /// Networks and optimisers.
    pub model: OffModel,
    /// Index → env action.
    pub actions: ActionTable,
}

/// One chosen action of one env.
#[derive(Clone, Debug, PartialEq)]
pub struct Chosen {
    /// Discrete index.
    pub act_d: usize,
    /// Continuous parameters (unit space; empty for discrete learners).
    pub act_c: Vec<f32>,
    /// The env action.
    pub action: Action,
    /// max_a Q(s, a) of the state (0 for a random warm-up action).
    pub max_q: f32,
}

impl OffAgent {
    /// Fresh networks for `cfg.algo` on observations of `obs_dim` with `actions`.
    pub fn new(
        cfg: &Config,
        obs_dim: usize,
        actions: ActionTable,
        rng: &mut Rng,
    ) -> Result<OffAgent> {
        let model = match (cfg.algo, &actions) {
            (
                Algo::Dqn | Algo::DoubleDqn | Algo::DuelingDqn | Algo::D3qn,
                ActionTable::Discrete { actions: a, .. },
            ) => {
                let double = matches!(cfg.algo, Algo::DoubleDqn | Algo::D3qn);
                let dueling = matches!(cfg.algo, Algo::DuelingDqn | Algo::D3qn);
                OffModel::Dqn(DqnAgent::new(
                    obs_dim,
                    a.len(),
                    &cfg.hidden,
                    double,
                    dueling,
                    rng,
                ))
            }
            (Algo::PDqn | Algo::MpDqn, ActionTable::Param(spec)) => {
                let slots = (0..spec.choices.len())
                    .map(|k| {
                        let o = spec.param_offset(k);
                        (o..o + spec.choices[k].params.len()).collect()
                    })
                    .collect();
                OffModel::Pdqn(PdqnAgent::new(
                    obs_dim,
                    slots,
                    &cfg.hidden,
                    cfg.algo == Algo::MpDqn,
                    rng,
                ))
            }
            (a, t) => {
                return Err(LearnError::Config(format!(
                    "`{}` cannot act in the {} action space",
                    a.name(),
                    match t {
                        ActionTable::Discrete { .. } => "discrete (`high`)",
                        ActionTable::Param(_) => "parameterized",
                    }
                )));
            }
        };
        Ok(OffAgent { model, actions })
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        match &self.model {
            OffModel::Dqn(a) => a.obs_dim(),
            OffModel::Pdqn(a) => a.obs_dim(),
        }
    }

    /// Width of the stored continuous action (0 for discrete learners).
    pub fn act_dim(&self) -> usize {
        match &self.model {
            OffModel::Dqn(_) => 0,
            OffModel::Pdqn(a) => a.n_params(),
        }
    }

    /// Discrete choices.
    pub fn n_choices(&self) -> usize {
        match &self.model {
            OffModel::Dqn(a) => a.n_actions,
            OffModel::Pdqn(a) => a.n_actions(),
        }
    }

    fn to_action(&self, k: usize, params: &[f32]) -> Action {
        match &self.actions {
            ActionTable::Discrete { actions, .. } => {
                actions.get(k).cloned().unwrap_or(Action::NoOp)
            }
            ActionTable::Param(spec) => {
                let unit: Vec<f64> = params.iter().map(|&v| v as f64).collect();
                spec.decode_unit(k, &unit).unwrap_or(Action::NoOp)
            }
        }
    }

    /// ε-greedy actions for `n` rows of observations (ε = 0: greedy); `noise` is the Gaussian
    /// parameter noise of parameterized learners.
    pub fn act(&self, obs: &[f32], n: usize, eps: f64, noise: f64, rng: &mut Rng) -> Vec<Chosen> {
        match &self.model {
            OffModel::Dqn(a) => a
                .act(obs, n, eps, rng)
                .into_iter()
                .map(|(k, q)| Chosen {
                    act_d: k,
                    act_c: Vec::new(),
                    action: self.to_action(k, &[]),
                    max_q: q,
                })
                .collect(),
            OffModel::Pdqn(a) => a
                .act(obs, n, eps, noise, rng)
                .into_iter()
                .map(|c| Chosen {
                    action: self.to_action(c.k, &c.params),
                    act_d: c.k,
                    act_c: c.params,
                    max_q: c.max_q,
                })
                .collect(),
        }
    }

    /// A uniformly random action (the warm-up's).
    pub fn random(&self, rng: &mut Rng) -> Chosen {
        let k = rng.below(self.n_choices() as u64) as usize;
        let act_c: Vec<f32> = (0..self.act_dim())
            .map(|_| rng.uniform(-1.0, 1.0) as f32)
            .collect();
        Chosen {
            action: self.to_action(k, &act_c),
            act_d: k,
            act_c,
            max_q: 0.0,
        }
    }

    /// One gradient update on `s` with `cfg`'s hyper-parameters.
    pub fn update(&mut self, s: &Sample, cfg: &Config) -> UpdateStats {
        let p = UpdateParams::of(cfg);
        match &mut self.model {
            OffModel::Dqn(a) => a.update(s, &p),
            OffModel::Pdqn(a) => a.update(s, &p),
        }
    }

    /// Mean |∂ max_a Q / ∂ input| per feature over `n` rows.
    pub fn saliency(&self, obs: &[f32], n: usize) -> Vec<f32> {
        match &self.model {
            OffModel::Dqn(a) => a.saliency(obs, n),
            OffModel::Pdqn(a) => a.saliency(obs, n),
        }
    }

    /// Gradient updates done.
    pub fn updates(&self) -> u64 {
        match &self.model {
            OffModel::Dqn(a) => a.updates,
            OffModel::Pdqn(a) => a.updates,
        }
    }
}

/// The trainer's position (the networks' optimisers live in [`OffAgent`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OffTrainState {
    /// Env steps done.
    pub steps: u64,
    /// Metrics rows written.
    pub rows: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// The learner's RNG (acting, sampling).
    pub rng: Rng,
}

/// A saved off-policy agent (`latest.json`, `best.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OffCheckpoint {
    /// [`OFF_VERSION`].
    pub version: u32,
    /// Training configuration.
    pub config: Config,
    /// The task trained on (with the observation set applied).
    pub task: TaskConfig,
    /// Networks, optimisers, action table.
    pub agent: OffAgent,
    /// The trainer's position (absent in a policy-only export).
    pub train: Option<OffTrainState>,
}

impl OffCheckpoint {
    /// Writes the checkpoint atomically.
    pub fn save(&self, path: &Path) -> std::result::Result<(), CheckpointError> {
        save_json(self, path)
    }

    /// Parses and checks a checkpoint's text (`path` names it in errors).
    pub fn from_text(
        text: &str,
        path: &Path,
    ) -> std::result::Result<OffCheckpoint, CheckpointError> {
        let p = path.display().to_string();
        let bad = |msg: String| CheckpointError::Corrupt {
            path: p.clone(),
            msg,
        };
        let c: OffCheckpoint = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
        if c.version != OFF_VERSION {
            return Err(bad(format!(
                "version {} (expected {OFF_VERSION})",
                c.version
            )));
        }
        let nets_ok = |m: &crate::learn::nn::Mlp| !m.layers.is_empty() && layers_consistent(m);
        let ok = match &c.agent.model {
            OffModel::Dqn(a) => {
                let out = if a.dueling {
                    1 + a.n_actions
                } else {
                    a.n_actions
                };
                nets_ok(&a.q)
                    && nets_ok(&a.target)
                    && a.q.out() == out
                    && matches!(&c.agent.actions, ActionTable::Discrete { actions, .. } if actions.len() == a.n_actions)
            }
            OffModel::Pdqn(a) => {
                nets_ok(&a.q)
                    && nets_ok(&a.x)
                    && nets_ok(&a.q_target)
                    && nets_ok(&a.x_target)
                    && a.q.inp() == a.x.inp() + a.x.out()
                    && a.q.out() == a.slots.len()
                    && a.slots.iter().flatten().all(|&j| j < a.x.out())
                    && matches!(&c.agent.actions, ActionTable::Param(s) if s.choices.len() == a.slots.len() && s.param_len() == a.x.out())
            }
        };
        if !ok {
            return Err(bad(
                "network shapes do not match each other or the action table".into(),
            ));
        }
        Ok(c)
    }

    /// Reads and checks a checkpoint.
    pub fn load(path: &Path) -> std::result::Result<OffCheckpoint, CheckpointError> {
        let bytes = read_checkpoint(path)?;
        OffCheckpoint::from_text(&String::from_utf8_lossy(&bytes), path)
    }

    /// The agent as a policy: greedy, or ε-greedy with ε = `off.eps_end` (the "stochastic"
    /// policy of the PPO family's reports); no parameter noise, no Q log.
    pub fn policy(&self, greedy: bool) -> OffPolicy {
        OffPolicy {
            agent: self.agent.clone(),
            eps: if greedy { 0.0 } else { self.config.off.eps_end },
            noise: 0.0,
            q_log: None,
        }
    }
}

/// An off-policy agent as an [`agents::Policy`](crate::agents::Policy): greedy, or ε-greedy
/// with ε = `eps`. Every max-Q it computes is appended to `q_log` when one is attached.
pub struct OffPolicy {
    /// The agent.
    pub agent: OffAgent,
    /// ε (0 = greedy).
    pub eps: f64,
    /// Parameter noise std (parameterized learners).
    pub noise: f64,
    /// Where each step's max_a Q goes (Q-value tracking).
    pub q_log: Option<Arc<Mutex<Vec<f32>>>>,
}

impl Policy for OffPolicy {
    fn act(&mut self, input: &PolicyInput<'_>, rng: &mut Rng) -> Action {
        if input.obs.len() != self.agent.obs_dim() {
            return Action::NoOp;
        }
        let c = self.agent.act(input.obs, 1, self.eps, self.noise, rng);
        let Some(c) = c.into_iter().next() else {
            return Action::NoOp;
        };
        if let Some(log) = &self.q_log {
            log.lock().unwrap_or_else(|e| e.into_inner()).push(c.max_q);
        }
        c.action
    }
}

/// The task with `cfg.off.obs` applied (its feature set; the thesis' sets are in metres,
/// `hfo::features` `thesis.rs`).
pub fn task_for(cfg: &Config, task: &TaskConfig) -> Result<TaskConfig> {
    let mut t = task.clone();
    if let Some(f) = cfg.off.obs.features() {
        t.features = f;
    }
    Ok(t)
}

/// The action table of `cfg.off.action_space` for `env`'s learning agent.
pub fn action_table(cfg: &Config, env: &Env) -> Result<ActionTable> {
    Ok(match cfg.off.action_space {
        ActionSpace::High => {
            let unum = env.agent_ids().first().map(|p| p.unum).unwrap_or(11);
            let (actions, names) = high_level_actions(env.task(), unum);
            ActionTable::Discrete { actions, names }
        }
        ActionSpace::Low => ActionTable::Param(ActionSpec::hfo_low_level()),
        other => {
            return Err(LearnError::Config(format!(
                "action space `{}` is not available to `{}` in this build (use high or low)",
                other.name(),
                cfg.algo.name()
            )));
        }
    })
}

/// The off-policy training loop's state.
pub struct OffTrainer {
    /// Configuration.
    pub cfg: Config,
    /// Task (observation set applied).
    pub task: TaskConfig,
    /// The agent.
    pub agent: OffAgent,
    /// Position and RNG.
    pub state: OffTrainState,
    venv: VecEnv,
    obs: Vec<f32>,
    replay: ReplayBuffer,
    nstep: Vec<NStep>,
    sample: Sample,
    credit: u64,
    refill_until: u64,
    eps: EnvEpisodes,
    acc: (UpdateStats, u64),
    clock: RunClock,
    last_row_at: Instant,
}

impl OffTrainer {
    /// A fresh trainer.
    pub fn new(cfg: Config, task: TaskConfig) -> Result<OffTrainer> {
        cfg.validate().map_err(LearnError::Config)?;
        if !cfg.algo.is_off_policy() {
            return Err(LearnError::Config(format!(
                "`{}` is a PPO-family learner: train it with `learn::train`",
                cfg.algo.name()
            )));
        }
        if !matches!(
            cfg.algo,
            Algo::Dqn | Algo::DoubleDqn | Algo::DuelingDqn | Algo::D3qn | Algo::PDqn | Algo::MpDqn
        ) {
            return Err(LearnError::Config(format!(
                "`{}` is not implemented in this build (the DQN family, p-dqn and mp-dqn are)",
                cfg.algo.name()
            )));
        }
        let task = task_for(&cfg, &task)?;
        let env = Env::new(task.clone())?;
        one_learning_agent(&task.name, env.agent_ids().len())?;
        let table = action_table(&cfg, &env)?;
        let mut init = Seed(cfg.seed).stream(Stream::Learner, 0);
        let agent = OffAgent::new(&cfg, env.obs_dim(), table, &mut init)?;
        let state = OffTrainState {
            steps: 0,
            rows: 0,
            episodes: 0,
            rng: Seed(cfg.seed).stream(Stream::Learner, 1),
        };
        OffTrainer::assemble(cfg, task, agent, state)
    }

    /// Resumes from a checkpoint with its training state (fresh episodes, empty replay: see the
    /// module doc).
    pub fn resume(ck: OffCheckpoint) -> Result<OffTrainer> {
        let state = ck.train.ok_or_else(|| {
            LearnError::Config("checkpoint has no training state to resume".into())
        })?;
        OffTrainer::assemble(ck.config, ck.task, ck.agent, state)
    }

    fn assemble(
        cfg: Config,
        task: TaskConfig,
        agent: OffAgent,
        state: OffTrainState,
    ) -> Result<OffTrainer> {
        let b = cfg.num_envs;
        let mut venv = training_envs(&cfg, &task, agent.obs_dim(), "agent")?;
        let obs = venv
            .reset(Some(cfg.seed.wrapping_add(state.rows.wrapping_mul(7919))))?
            .to_vec();
        let replay = ReplayBuffer::new(cfg.off.buffer_size, agent.obs_dim(), agent.act_dim())
            .map_err(LearnError::Config)?;
        let nstep = (0..b)
            .map(|_| NStep::new(cfg.off.n_step, cfg.gamma))
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(LearnError::Config)?;
        let refill_until = if state.steps > 0 {
            state.steps + cfg.off.learning_starts
        } else {
            0
        };
        Ok(OffTrainer {
            clock: RunClock::new(state.steps),
            cfg,
            task,
            agent,
            state,
            venv,
            obs,
            replay,
            nstep,
            sample: Sample::default(),
            credit: 0,
            refill_until,
            eps: EnvEpisodes::new(b),
            acc: (UpdateStats::default(), 0),
            last_row_at: Instant::now(),
        })
    }

    /// The replay buffer.
    pub fn replay(&self) -> &ReplayBuffer {
        &self.replay
    }

    /// The checkpoint of the current state.
    pub fn checkpoint(&self) -> OffCheckpoint {
        OffCheckpoint {
            version: OFF_VERSION,
            config: self.cfg.clone(),
            task: self.task.clone(),
            agent: self.agent.clone(),
            train: Some(self.state.clone()),
        }
    }

    /// ε at the current step.
    pub fn epsilon(&self) -> f64 {
        LinearSchedule {
            start: self.cfg.off.eps_start,
            end: self.cfg.off.eps_end,
            steps: self.cfg.off.eps_steps,
        }
        .value(self.state.steps)
    }

    fn warming_up(&self) -> bool {
        self.state.steps < self.cfg.off.learning_starts.max(self.refill_until)
    }

    /// One vector step of every env, its transitions stored, and the updates it pays for.
    pub fn step(&mut self) -> Result<()> {
        let (b, d) = (self.cfg.num_envs, self.agent.obs_dim());
        let fresh = self.state.steps < self.cfg.off.learning_starts;
        let chosen: Vec<Chosen> = if fresh {
            (0..b)
                .map(|_| self.agent.random(&mut self.state.rng))
                .collect()
        } else {
            let eps = self.epsilon();
            self.agent.act(
                &self.obs,
                b,
                eps,
                self.cfg.off.param_noise,
                &mut self.state.rng,
            )
        };
        let actions: Vec<Action> = chosen.iter().map(|c| c.action).collect();
        self.venv.step(&actions)?;
        for (e, c) in chosen.iter().enumerate() {
            let r = self.venv.rewards()[e];
            let (term, trunc) = (self.venv.terminated()[e], self.venv.truncated()[e]);
            let info = &self.venv.infos()[e];
            let now = &self.venv.obs()[e * d..(e + 1) * d];
            // A finished episode's next state is its final observation; without one (never for
            // HFO's statuses) the step is stored as terminal.
            let (next, term) = if term || trunc {
                match &info.final_obs {
                    Some(f) if f.len() == d => (f.as_slice(), term),
                    _ => (now, true),
                }
            } else {
                (now, false)
            };
            let replay = &mut self.replay;
            self.nstep[e]
                .push(
                    &self.obs[e * d..(e + 1) * d],
                    c.act_d,
                    &c.act_c,
                    r * self.cfg.reward_scale,
                    next,
                    term,
                    trunc && !term,
                    |t| replay.push(t),
                )
                .map_err(LearnError::Config)?;
            let done = self.venv.terminated()[e] || self.venv.truncated()[e];
            if self.eps.step(e, r, done, self.venv.infos()[e].success) {
                self.state.episodes += 1;
            }
        }
        self.obs.copy_from_slice(self.venv.obs());
        self.state.steps += b as u64;
        if self.warming_up() || self.replay.is_empty() {
            return Ok(());
        }
        self.credit += b as u64;
        while self.credit >= self.cfg.off.train_freq {
            self.credit -= self.cfg.off.train_freq;
            self.replay
                .sample(
                    self.cfg.off.batch_size,
                    &mut self.state.rng,
                    &mut self.sample,
                )
                .map_err(LearnError::Config)?;
            let u = self.agent.update(&self.sample, &self.cfg);
            let (a, n) = &mut self.acc;
            a.q_loss += u.q_loss;
            a.actor_loss += u.actor_loss;
            a.q_mean += u.q_mean;
            a.target_mean += u.target_mean;
            a.grad_norm += u.grad_norm;
            *n += 1;
        }
        Ok(())
    }

    /// The periodic evaluation ([`EvalSchedule`]): `periodic_eval_episodes` ε-greedy and greedy
    /// episodes, the greedy ones with the Q-value tracking.
    fn periodic_eval(&mut self, m: &mut Metrics) -> Result<()> {
        let steps = self.state.steps;
        let Some(due) = self.clock.eval_due(&self.cfg, steps) else {
            return Ok(());
        };
        let ck = OffCheckpoint {
            train: None,
            ..self.checkpoint()
        };
        let (n, seed) = (due.episodes, due.seed);
        let sto = Saved::OffPolicy(ck.clone()).evaluate_on(&ck.task, n, seed, false, |_| {})?;
        let (gre, q) = q_tracking(&ck, n, seed)?;
        m.set_eval(&sto, &gre);
        m.eval_max_q = Some(q.0);
        m.eval_disc_return = Some(q.1);
        self.clock.eval_done(&self.cfg, steps, due);
        Ok(())
    }

    /// Mean |∂ max_a Q / ∂ input| per feature over up to `off.saliency_states` states of the
    /// replay buffer (the most recent ones).
    pub fn saliency(&self) -> Vec<f32> {
        let n = self.replay.len().min(self.cfg.off.saliency_states);
        if n == 0 {
            return vec![0.0; self.agent.obs_dim()];
        }
        let idx: Vec<usize> = (0..n).collect();
        let mut s = Sample::default();
        self.replay.gather(&idx, &mut s);
        self.agent.saliency(&s.obs, n)
    }
}

impl RowTrainer for OffTrainer {
    fn done(&self) -> bool {
        self.state.steps >= self.cfg.total_steps
    }

    /// Steps until the next metrics row is due (or the budget is spent) and returns the row.
    fn iterate(&mut self) -> Result<Metrics> {
        let every = self.cfg.off.log_every.max(self.cfg.num_envs as u64);
        let until = ((self.state.steps / every + 1) * every)
            .min(self.cfg.total_steps.max(self.state.steps + 1));
        while self.state.steps < until {
            self.step()?;
        }
        self.state.rows += 1;
        let (a, n) = std::mem::take(&mut self.acc);
        let nf = n.max(1) as f64;
        let secs = self.clock.secs();
        let row_secs = self.last_row_at.elapsed().as_secs_f64();
        self.last_row_at = Instant::now();
        let mut m = Metrics {
            update: self.agent.updates(),
            steps: self.state.steps,
            episodes: self.state.episodes,
            policy_loss: a.actor_loss / nf,
            value_loss: a.q_loss / nf,
            grad_norm: a.grad_norm / nf,
            lr: self.cfg.lr as f64,
            steps_per_sec: self.clock.steps_per_sec(self.state.steps, secs),
            secs,
            learn_secs: row_secs,
            epsilon: if self.state.steps < self.cfg.off.learning_starts {
                1.0
            } else {
                self.epsilon()
            },
            q_mean: a.q_mean / nf,
            target_mean: a.target_mean / nf,
            ..Metrics::default()
        };
        self.eps.window.fill(&mut m);
        self.periodic_eval(&mut m)?;
        m.eval_secs = self.clock.eval_secs();
        Ok(m)
    }

    fn save(&mut self, path: &Path, _best_rate: f64) -> Result<()> {
        Ok(self.checkpoint().save(path)?)
    }

    fn after_row(&self) -> (usize, bool) {
        let every = self.cfg.checkpoint_every.max(1);
        (self.eps.window.len(), self.state.rows.is_multiple_of(every))
    }
}

/// Runs `episodes` greedy episodes of `ck` on its task, returning the evaluation and the
/// Q-value tracking pair (mean max_a Q over the visited states, mean discounted return
/// collected from those states with the config's γ).
pub fn q_tracking(
    ck: &OffCheckpoint,
    episodes: u64,
    seed: u64,
) -> Result<(EvalReport, (f64, f64))> {
    let mut env = Env::new(ck.task.clone())?;
    let log = Arc::new(Mutex::new(Vec::new()));
    let mut pol = OffPolicy {
        q_log: Some(log.clone()),
        ..ck.policy(true)
    };
    let gamma = ck.config.gamma as f64;
    let mut rewards: Vec<f64> = Vec::new();
    let mut ret_sum = 0f64;
    let mut states = 0u64;
    let (mut done, mut goals, mut goal_steps) = (0u64, 0u64, 0u64);
    rollout(
        &mut env,
        &mut pol,
        Controls::FirstAgent,
        episodes,
        seed,
        false,
        |v| {
            rewards.push(v.rewards.first().copied().unwrap_or(0.0) as f64);
            if v.done() {
                let mut g = 0f64;
                for r in rewards.iter().rev() {
                    g = r + gamma * g;
                    ret_sum += g;
                }
                states += rewards.len() as u64;
                rewards.clear();
                done += 1;
                if v.info.success {
                    goals += 1;
                    goal_steps += v.episode_step;
                }
            }
        },
    )?;
    let q = log.lock().unwrap_or_else(|e| e.into_inner());
    let used = (states as usize).min(q.len());
    let mean_q = q[..used].iter().map(|&v| v as f64).sum::<f64>() / used.max(1) as f64;
    let mean_ret = ret_sum / states.max(1) as f64;
    let rate = goals as f64 / done.max(1) as f64;
    let report = EvalReport {
        task: ck.task.name.clone(),
        policy: format!("{} (greedy)", ck.config.algo.name()),
        seed,
        episodes: done,
        goals,
        success_rate: rate,
        wilson95: crate::stats::wilson95(goals, done),
        avg_steps_to_goal: if goals > 0 {
            goal_steps as f64 / goals as f64
        } else {
            0.0
        },
        avg_episode_steps: states as f64 / done.max(1) as f64,
        status_counts: Default::default(),
        steps_per_second: 0.0,
    };
    Ok((report, (mean_q, mean_ret)))
}

/// Where [`train_off`] put its files.
pub type OffSummary = RunSummary<OffCheckpoint>;

/// Trains to the budget, writing into `out` the PPO family's files (`config.toml`, `task.toml`,
/// `metrics.csv`, `metrics.jsonl`, `latest.json`, `best.json`) and `saliency.csv`. `progress`
/// sees every row and returns false to stop early (the latest checkpoint is written first).
pub fn train_off(
    mut t: OffTrainer,
    out: &Path,
    mut progress: impl FnMut(&Metrics) -> bool,
) -> Result<OffSummary> {
    start_run_dir(out, &t.cfg, &t.task)?;
    let mut files = MetricsFiles::create(out, t.state.rows > 0)?;
    let mut checkpoints = RunCheckpoints::new(out, -1.0);
    let (last, stopped) = run_rows(&mut t, &mut files, &mut checkpoints, &mut progress)?;
    write_saliency(&t, &out.join("saliency.csv"))?;
    let ck = t.checkpoint();
    RunSummary::finish(out, &checkpoints, last, stopped, ck, OffCheckpoint::save)
}

/// `saliency.csv`: `index,name,saliency` per observation feature.
fn write_saliency(t: &OffTrainer, path: &Path) -> Result<()> {
    let s = t.saliency();
    let teammates = (t.task.offense_agents + t.task.offense_npcs).saturating_sub(1);
    let opponents = t.task.defense_agents + t.task.defense_npcs;
    let names = crate::hfo::features::feature_names(t.task.features, teammates, opponents);
    let mut text = String::from("index,name,saliency\n");
    for (i, v) in s.iter().enumerate() {
        let name = names.get(i).map(|f| f.name.as_str()).unwrap_or("");
        text.push_str(&format!("{i},{name},{v}\n"));
    }
    write_file(path, &text)
}

/// Either kind of saved agent, told apart by the config's algorithm: what `eval --checkpoint`,
/// `train --resume` and the run report read.
#[derive(Clone, Debug)]
pub enum Saved {
    /// A PPO-family checkpoint.
    OnPolicy(crate::learn::checkpoint::Checkpoint),
    /// An off-policy checkpoint.
    OffPolicy(OffCheckpoint),
}

impl Saved {
    /// Reads a checkpoint of either kind. A file that is not JSON, or whose `config.algo` is not
    /// an off-policy learner, is read (and its errors reported) as a PPO-family checkpoint.
    pub fn load(path: &Path) -> std::result::Result<Saved, CheckpointError> {
        use crate::learn::checkpoint::Checkpoint;
        let Ok(text) = std::fs::read_to_string(path) else {
            return Checkpoint::load(path).map(Saved::OnPolicy);
        };
        let algo = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| {
                v.get("config")
                    .and_then(|c| c.get("algo"))
                    .and_then(|a| a.as_str())
                    .and_then(Algo::parse)
            });
        match algo {
            Some(a) if a.is_off_policy() => {
                OffCheckpoint::from_text(&text, path).map(Saved::OffPolicy)
            }
            _ => Checkpoint::load(path).map(Saved::OnPolicy),
        }
    }

    /// Training configuration.
    pub fn config(&self) -> &Config {
        match self {
            Saved::OnPolicy(c) => &c.config,
            Saved::OffPolicy(c) => &c.config,
        }
    }

    /// The task trained on.
    pub fn task(&self) -> &TaskConfig {
        match self {
            Saved::OnPolicy(c) => &c.task,
            Saved::OffPolicy(c) => &c.task,
        }
    }

    /// Env steps trained (0 for a policy-only export).
    pub fn steps(&self) -> u64 {
        match self {
            Saved::OnPolicy(c) => c.train.as_ref().map(|t| t.steps).unwrap_or(0),
            Saved::OffPolicy(c) => c.train.as_ref().map(|t| t.steps).unwrap_or(0),
        }
    }

    /// The agent as a policy: greedy, or its stochastic form (sampling for the PPO family,
    /// ε = `off.eps_end` for the off-policy learners).
    pub fn policy(&self, greedy: bool) -> Box<dyn Policy> {
        match self {
            Saved::OnPolicy(c) => Box::new(crate::learn::agent::LearnedPolicy::new(
                c.agent.clone(),
                greedy,
            )),
            Saved::OffPolicy(c) => Box::new(c.policy(greedy)),
        }
    }

    /// Evaluates the agent on `task` (e.g. trained on `against-keeper-easy`, evaluated on
    /// `against-keeper`; the observation widths must match) with [`Saved::policy`], the PPO
    /// family's normaliser frozen.
    pub fn evaluate_on(
        &self,
        task: &TaskConfig,
        episodes: u64,
        seed: u64,
        greedy: bool,
        progress: impl FnMut(u64),
    ) -> Result<EvalReport> {
        let (obs_dim, stochastic) = match self {
            Saved::OnPolicy(c) => (c.agent.obs_dim(), ""),
            Saved::OffPolicy(c) => (c.agent.obs_dim(), " (ε-greedy)"),
        };
        let name = format!(
            "{}{}",
            self.config().algo.name(),
            if greedy { " (greedy)" } else { stochastic }
        );
        let mut pol = self.policy(greedy);
        evaluate_checkpoint(task, obs_dim, pol.as_mut(), &name, episodes, seed, progress)
    }
}
