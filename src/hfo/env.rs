//! [`Env`]: a Gymnasium-style environment over one HFO match.
//!
//! # How it works
//! 1. `Env::new(task)` builds the roster (HFO's uniform numbers), the NPCs, and the observation and
//!    action specs, so they can be queried before the first reset.
//! 2. `reset(Some(seed))` starts a new match from that seed (trial 1 placed at cycle 0);
//!    `reset(None)` continues the random streams and starts the next trial.
//! 3. `step(&actions)` (one action per controlled agent, in [`Env::agent_ids`] order):
//!    validate and shape each action into its command (librcsc rules), let every NPC choose its
//!    command, run one server cycle, read the referee's status, compute the observation (pure
//!    function of the state), the reward terms (pure function of the transition), and the outcome.
//! 4. Episode endings: `terminated` for GOAL, CAPTURED_BY_DEFENSE, OUT_OF_BOUNDS and a task success
//!    rule (go-to-ball); `truncated` for OUT_OF_TIME and the run's trial/frame limit. Never both.
//!
//! Step semantics ([`StepMode`]):
//!
//! | | `hfo` (default) | `clean` |
//! |---|---|---|
//! | cycles per `step` | 1, or 4 on a terminal step (the terminal cycle + 3 hidden NOOPs) | always 1 |
//! | observation returned with a terminal status | the next episode's first observation (as HFO); the terminal state's features are in `info.final_obs` | the terminal state's |
//! | next call after a terminal step | continues the next episode (autoreset, as HFO) | `reset()` required (`EnvError::NeedsReset`) |
//! | first observation of a run | HFO's pre-placement world (self at (−33, −37), ball at the centre, others invalid) | the placed state at cycle 0 |
//! | `reset(None)` | right after a terminal step: the episode HFO already began; otherwise places a new trial at once (a trainer reset) | places a new trial at once |
//! | commands | librcsc's shaping | librcsc's shaping |

use crate::hfo::Status;
use crate::hfo::actions::{self, Action, ActionError};
use crate::hfo::features;
use crate::hfo::npc::{Npc, NpcFactory, NpcRole};
use crate::hfo::rewards::{self, Potentials, RewardMemory, RewardTerms};
use crate::hfo::spec::{ActionSpec, ObservationSpec};
use crate::hfo::tasks::{StepMode, SuccessRule, TaskConfig};
use crate::seed::{Rng, Seed, Stream};
use crate::sim::{
    Command, Event, Match, MatchState, PlayerId, RefereeMessage, Roster, Side, SimError, Slot,
    Snapshot,
};
use crate::skills;
use crate::skills::Body;
use serde::{Deserialize, Serialize};

/// Errors of the environment.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// The task is not valid.
    #[error("invalid task: {0}")]
    InvalidTask(String),
    /// An action was rejected.
    #[error(transparent)]
    Action(#[from] ActionError),
    /// Wrong number of actions.
    #[error("expected {expected} actions (one per controlled agent), got {got}")]
    ActionCount {
        /// Agents.
        expected: usize,
        /// Given.
        got: usize,
    },
    /// `step` after a terminal step in `clean` mode, or before the first `reset`.
    #[error("the episode is over (or never started): call reset()")]
    NeedsReset,
    /// The run's trial or frame limit was reached (HFO_FINISHED).
    #[error("the run is finished (trial or frame limit reached)")]
    Finished,
    /// The simulation refused a state or command.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Env `env` of a [`crate::hfo::VecEnv`] panicked (a bug, e.g. in a plugged-in NPC); the panic
    /// was caught on the thread that stepped it. That env's state is unspecified until its next
    /// `reset(Some(seed))`; the other envs were stepped as usual.
    #[error("env {env} panicked: {message}")]
    Panicked {
        /// Index of the env in its `VecEnv`.
        env: usize,
        /// The panic's message.
        message: String,
    },
    /// [`Env::restore`] was given a snapshot of another task, or an env whose scripted players
    /// cannot save their memory was asked for a [`Env::snapshot`].
    #[error("env snapshot: {0}")]
    Snapshot(String),
}

/// Everything that decides an env's future between two steps ([`Env::snapshot`],
/// [`Env::restore`]): the match with its random streams, every scripted player's memory
/// ([`Npc::save`]) and random stream, and the env's own episode bookkeeping (reward potentials
/// and memory, last-action flags, the current observation, the counters). Plain data with serde,
/// so a training checkpoint can carry one per env and a resumed run continues bit-identically.
/// Not included: the last step's [`StepInfo`] and rewards (a restored env reports a fresh info,
/// as after `reset`), and the cycle recording.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnvSnapshot {
    /// The match (state and streams); `None` before the first reset.
    pub sim: Option<Snapshot>,
    /// Each scripted player's [`Npc::save`], in slot order.
    pub npcs: Vec<serde_json::Value>,
    /// Each scripted player's random stream.
    pub npc_rngs: Vec<Rng>,
    /// The current observation (all agents, flat).
    pub obs: Vec<f32>,
    /// Reward potentials of the previous step, per agent.
    pub prev_pot: Vec<Option<Potentials>>,
    /// Reward memory of the episode, per agent.
    pub memory: Vec<RewardMemory>,
    /// HFO's last-action status, per agent.
    pub last_ok: Vec<bool>,
    /// Episode counter.
    pub episode: u64,
    /// Agent steps in the current episode.
    pub episode_steps: u64,
    /// A `reset` is required before the next step.
    pub needs_reset: bool,
    /// The seed of the current match.
    pub seed: u64,
    /// An `hfo` terminal step already began the next episode.
    pub autoreset_pending: bool,
}

/// What `step` tells besides observation and reward.
#[derive(Debug, Default, PartialEq)]
pub struct StepInfo {
    /// HFO status of the step (the terminal status on a terminal step).
    pub status: Status,
    /// The episode succeeded (per the task's success rule).
    pub success: bool,
    /// Server cycle of the returned observation.
    pub cycle: u64,
    /// 0-based episode counter of the episode the step belonged to.
    pub episode: u64,
    /// Agent steps taken in that episode, including this one.
    pub episode_steps: u64,
    /// Reward terms, one per agent.
    pub reward_terms: Vec<RewardTerms>,
    /// HFO's last-action status per agent.
    pub last_action_ok: Vec<bool>,
    /// On a terminal step in `hfo` mode: the terminal state's observations (all agents, flat).
    pub final_obs: Option<Vec<f32>>,
    /// Hidden NOOP cycles run inside this step (3 on a terminal `hfo` step).
    pub hidden_steps: u32,
    /// Referee message of the step's (first) cycle.
    pub referee: Option<RefereeMessage>,
    /// The commands sent by the agents in the step's first cycle.
    pub commands: Vec<Command>,
}

impl Clone for StepInfo {
    fn clone(&self) -> Self {
        let mut c = StepInfo::default();
        c.clone_from(self);
        c
    }

    /// Reuses the vectors' storage (a `VecEnv` copies every env's info every step).
    fn clone_from(&mut self, s: &Self) {
        self.status = s.status;
        self.success = s.success;
        self.cycle = s.cycle;
        self.episode = s.episode;
        self.episode_steps = s.episode_steps;
        self.reward_terms.clone_from(&s.reward_terms);
        self.last_action_ok.clone_from(&s.last_action_ok);
        self.final_obs.clone_from(&s.final_obs);
        self.hidden_steps = s.hidden_steps;
        self.referee = s.referee;
        self.commands.clone_from(&s.commands);
    }
}

/// One server cycle as the env ran it (recorded when [`Env::set_recording`] is on).
#[derive(Clone, Debug, PartialEq)]
pub struct CycleRecord {
    /// The state at the cycle, when the commands were received.
    pub state_before: MatchState,
    /// Every player's command of the cycle (index as in `MatchState::players`).
    pub commands: Vec<Command>,
    /// A hidden NOOP cycle of HFO's terminal-step protocol.
    pub hidden: bool,
    /// The referee message broadcast after the cycle (at `state_before.time + 1`).
    pub referee: Option<RefereeMessage>,
}

/// One step's result (borrowed from the env).
pub struct Step<'a> {
    /// Observations of all agents, flat: agent `i` is `obs[i*dim..(i+1)*dim]`.
    pub obs: &'a [f32],
    /// Rewards, one per agent.
    pub rewards: &'a [f32],
    /// The episode ended by the rules of the game (goal, capture, out of bounds, task success).
    pub terminated: bool,
    /// The episode was cut off (time limit, run limit).
    pub truncated: bool,
    /// Everything else.
    pub info: &'a StepInfo,
}

/// A Gymnasium-style HFO environment.
pub struct Env {
    task: TaskConfig,
    roster: Roster,
    factory: Box<dyn NpcFactory>,
    agents: Vec<PlayerId>,
    npc_ids: Vec<(PlayerId, NpcRole)>,
    m: Option<Match>,
    agent_idx: Vec<usize>,
    npcs: Vec<(usize, Box<dyn Npc>)>,
    npc_rngs: Vec<Rng>,
    obs_dim: usize,
    obs: Vec<f32>,
    rewards: Vec<f32>,
    info: StepInfo,
    /// The buffer `info.final_obs` reuses (no allocation when an episode ends).
    final_obs_spare: Vec<f32>,
    prev_pot: Vec<Option<Potentials>>,
    now_pot: Vec<Potentials>,
    memory: Vec<RewardMemory>,
    last_ok: Vec<bool>,
    commands: Vec<Command>,
    feat: Vec<f32>,
    episode: u64,
    episode_steps: u64,
    needs_reset: bool,
    seed: Seed,
    recording: Option<Vec<CycleRecord>>,
    in_hidden: bool,
    /// An `hfo` terminal step already began the next episode and nothing has happened since.
    autoreset_pending: bool,
}

impl Env {
    /// An environment whose scripted players come from `factory`.
    pub fn with_npcs(task: TaskConfig, factory: Box<dyn NpcFactory>) -> Result<Env, EnvError> {
        task.validate().map_err(EnvError::InvalidTask)?;
        let roster_full = Roster::hfo(
            task.offense_agents + task.offense_npcs,
            task.defense_agents + task.defense_npcs,
        )?;
        // HFO: offense agents take the sorted first unums of the priority list; NPCs the rest.
        let off_order: [u8; 10] = [11, 7, 8, 9, 10, 6, 3, 2, 4, 5];
        let n_off = task.offense_agents + task.offense_npcs;
        let mut off_agents: Vec<u8> = off_order[..task.offense_agents].to_vec();
        off_agents.sort_unstable();
        let off_npcs: Vec<u8> = off_order[task.offense_agents..n_off].to_vec();
        // Defense: NPCs fill the first slots (goalie first), agents take the last ones; with
        // `agent_play_goalie` an agent takes the goalie's unum 1 and the NPCs start at unum 2.
        let def_order: [u8; 11] = [1, 2, 3, 4, 5, 6, 7, 8, 11, 9, 10];
        let n_def = task.defense_agents + task.defense_npcs;
        let (def_npcs, def_agents): (Vec<u8>, Vec<u8>) = if task.agent_play_goalie {
            let field = &def_order[1..n_def];
            let mut agents = vec![1];
            agents.extend_from_slice(&field[task.defense_npcs..]);
            (field[..task.defense_npcs].to_vec(), agents)
        } else {
            (
                def_order[..task.defense_npcs].to_vec(),
                def_order[task.defense_npcs..n_def].to_vec(),
            )
        };
        let mut agents: Vec<PlayerId> = off_agents
            .iter()
            .map(|&u| PlayerId {
                side: Side::Left,
                unum: u,
            })
            .collect();
        agents.extend(def_agents.iter().map(|&u| PlayerId {
            side: Side::Right,
            unum: u,
        }));
        let mut npc_ids: Vec<(PlayerId, NpcRole)> = off_npcs
            .iter()
            .map(|&u| {
                (
                    PlayerId {
                        side: Side::Left,
                        unum: u,
                    },
                    NpcRole::Attacker,
                )
            })
            .collect();
        npc_ids.extend(def_npcs.iter().map(|&u| {
            (
                PlayerId {
                    side: Side::Right,
                    unum: u,
                },
                if u == 1 {
                    NpcRole::Goalie
                } else {
                    NpcRole::Defender
                },
            )
        }));
        let roster = Roster {
            left: roster_full.left,
            right: roster_full
                .right
                .into_iter()
                .map(|s| Slot {
                    unum: s.unum,
                    goalie: s.unum == 1,
                })
                .collect(),
        };
        let n_agents = agents.len();
        let obs_dim = Env::obs_dim_for(&task, &agents, &roster);
        // One observation row per agent of one width: offense and defense agents have the same
        // low-level width (58 + 9T + 9O + 1 counts all players either way) but not high-level.
        if let Some(other) = agents
            .iter()
            .find(|a| Env::obs_dim_for(&task, std::slice::from_ref(a), &roster) != obs_dim)
        {
            return Err(EnvError::InvalidTask(format!(
                "agents on both sides see observations of different sizes with {:?} features (agent {other:?}); \
                 use low-level features or agents on one side",
                task.features
            )));
        }
        Ok(Env {
            roster,
            factory,
            agents,
            npc_ids,
            m: None,
            agent_idx: Vec::new(),
            npcs: Vec::new(),
            npc_rngs: Vec::new(),
            obs_dim,
            obs: vec![0.0; obs_dim * n_agents],
            rewards: vec![0.0; n_agents],
            info: StepInfo::default(),
            final_obs_spare: Vec::new(),
            prev_pot: vec![None; n_agents],
            now_pot: Vec::with_capacity(n_agents),
            memory: vec![RewardMemory::default(); n_agents],
            last_ok: vec![false; n_agents],
            commands: Vec::new(),
            feat: Vec::with_capacity(obs_dim),
            episode: 0,
            episode_steps: 0,
            needs_reset: true,
            seed: Seed(0),
            recording: None,
            in_hidden: false,
            autoreset_pending: false,
            task,
        })
    }

    fn obs_dim_for(task: &TaskConfig, agents: &[PlayerId], roster: &Roster) -> usize {
        let side = agents.first().map(|a| a.side).unwrap_or(Side::Left);
        let (own, other) = match side {
            Side::Left => (roster.left.len(), roster.right.len()),
            Side::Right => (roster.right.len(), roster.left.len()),
        };
        features::feature_count(task.features, own.saturating_sub(1), other)
    }

    /// The task.
    pub fn task(&self) -> &TaskConfig {
        &self.task
    }

    /// The controlled agents, in the order of `step`'s actions and of the observation rows.
    pub fn agent_ids(&self) -> &[PlayerId] {
        &self.agents
    }

    /// Observation spec (available before the first reset).
    pub fn observation_spec(&self) -> ObservationSpec {
        let side = self.agents.first().map(|a| a.side).unwrap_or(Side::Left);
        let (own, other) = match side {
            Side::Left => (self.roster.left.len(), self.roster.right.len()),
            Side::Right => (self.roster.right.len(), self.roster.left.len()),
        };
        ObservationSpec::new(self.task.features, own.saturating_sub(1), other)
    }

    /// Action spec: HFO's parameterized action space (available before the first reset).
    pub fn action_spec(&self) -> ActionSpec {
        ActionSpec::hfo_low_level()
    }

    /// Observation size per agent.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// The current match state (after the first reset).
    pub fn state(&self) -> Option<&MatchState> {
        self.m.as_ref().map(|m| m.state())
    }

    /// The running match (for replay tools and renderers).
    pub fn sim(&self) -> Option<&Match> {
        self.m.as_ref()
    }

    /// Mutable access to the match: crate-internal, for the trace replay that restores recorded
    /// trial starts (a caller outside could rewrite the state behind the observation's back).
    pub(crate) fn sim_mut(&mut self) -> Option<&mut Match> {
        self.m.as_mut()
    }

    /// Starts an episode. `Some(seed)`: a new match from that seed. `None`: the next trial of the
    /// current match (or, right after an `hfo` terminal step, the episode that already began).
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(&[f32], &StepInfo), EnvError> {
        let fresh_run = seed.is_some() || self.m.is_none();
        if fresh_run {
            self.seed = Seed(seed.unwrap_or(0));
            let m = Match::new(self.task.sim.clone(), &self.roster, self.seed)?;
            let st = m.state();
            self.agent_idx = self
                .agents
                .iter()
                .map(|id| st.index_of(*id).expect("roster agent"))
                .collect();
            self.npcs = self
                .npc_ids
                .iter()
                .map(|(id, role)| {
                    (
                        st.index_of(*id).expect("roster npc"),
                        self.factory.make(*role, &self.task),
                    )
                })
                .collect();
            self.npc_rngs = (0..self.npcs.len() as u64)
                .map(|i| self.seed.stream(Stream::Npc, i))
                .collect();
            self.m = Some(m);
            self.episode = 0;
        } else if !self.autoreset_pending {
            // A trainer reset: place the next trial now.
            if let Some(m) = self.m.as_mut() {
                if m.state().referee.finished {
                    return Err(EnvError::Finished);
                }
                m.reset_field();
            }
            self.episode += 1;
        }
        self.autoreset_pending = false;
        for (_, npc) in &mut self.npcs {
            npc.reset();
        }
        self.episode_steps = 0;
        self.needs_reset = false;
        self.last_ok.iter_mut().for_each(|v| *v = false);
        self.memory
            .iter_mut()
            .for_each(|m| *m = RewardMemory::default());
        let pre_placement = fresh_run && self.task.step_mode == StepMode::Hfo;
        self.observe(pre_placement);
        self.prev_pot = (0..self.agents.len()).map(|_| None).collect();
        self.info = StepInfo {
            status: Status::InGame,
            cycle: self.m.as_ref().map(|m| m.state().time).unwrap_or(0),
            episode: self.episode,
            last_action_ok: self.last_ok.clone(),
            reward_terms: vec![RewardTerms::default(); self.agents.len()],
            ..StepInfo::default()
        };
        Ok((&self.obs, &self.info))
    }

    /// The env's state between two steps ([`EnvSnapshot`]); an error when a scripted player cannot
    /// save its memory ([`Npc::save`] gave `None`).
    pub fn snapshot(&self) -> Result<EnvSnapshot, EnvError> {
        let npcs = self
            .npcs
            .iter()
            .enumerate()
            .map(|(k, (_, npc))| {
                npc.save().ok_or_else(|| {
                    EnvError::Snapshot(format!(
                        "scripted player {k} ({:?}) cannot save its memory",
                        self.npc_ids.get(k).map(|x| x.1)
                    ))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(EnvSnapshot {
            sim: self.m.as_ref().map(Match::snapshot),
            npcs,
            npc_rngs: self.npc_rngs.clone(),
            obs: self.obs.clone(),
            prev_pot: self.prev_pot.clone(),
            memory: self.memory.clone(),
            last_ok: self.last_ok.clone(),
            episode: self.episode,
            episode_steps: self.episode_steps,
            needs_reset: self.needs_reset,
            seed: self.seed.0,
            autoreset_pending: self.autoreset_pending,
        })
    }

    /// Puts the env in the state `snap` describes (taken by [`Env::snapshot`] of an env of the same
    /// task): the next `step` gives bit for bit what the snapshotted env's next step gave. The
    /// scripted players are built anew by the env's factory and given their saved memory. A
    /// snapshot that does not fit this env (other roster sizes, a state the simulation refuses, a
    /// player memory that does not parse) is an error and leaves the env needing a `reset`.
    pub fn restore(&mut self, snap: &EnvSnapshot) -> Result<(), EnvError> {
        self.needs_reset = true;
        self.m = None;
        let n = self.agents.len();
        let bad = |what: String| Err(EnvError::Snapshot(what));
        if snap.obs.len() != self.obs.len()
            || snap.prev_pot.len() != n
            || snap.memory.len() != n
            || snap.last_ok.len() != n
        {
            return bad(format!(
                "the snapshot has {} observation values for {} agents; this env has {} for {n}",
                snap.obs.len(),
                snap.last_ok.len(),
                self.obs.len()
            ));
        }
        if let Some(sim) = &snap.sim {
            if snap.npcs.len() != self.npc_ids.len() || snap.npc_rngs.len() != self.npc_ids.len() {
                return bad(format!(
                    "the snapshot has {} scripted players; this env has {}",
                    snap.npcs.len(),
                    self.npc_ids.len()
                ));
            }
            let m = Match::from_snapshot(self.task.sim.clone(), sim.clone())?;
            let st = m.state();
            let index = |id: &PlayerId| {
                st.index_of(*id).ok_or_else(|| {
                    EnvError::Snapshot(format!("player {id:?} is not in the snapshot's state"))
                })
            };
            let agent_idx = self
                .agents
                .iter()
                .map(index)
                .collect::<Result<Vec<_>, _>>()?;
            let mut npcs = Vec::with_capacity(self.npc_ids.len());
            for ((id, role), saved) in self.npc_ids.iter().zip(&snap.npcs) {
                let mut npc = self.factory.make(*role, &self.task);
                npc.load(saved).map_err(|e| {
                    EnvError::Snapshot(format!("scripted player {id:?} ({role:?}): {e}"))
                })?;
                npcs.push((index(id)?, npc));
            }
            self.agent_idx = agent_idx;
            self.npcs = npcs;
            self.npc_rngs.clone_from(&snap.npc_rngs);
            self.m = Some(m);
        }
        self.obs.copy_from_slice(&snap.obs);
        self.rewards.iter_mut().for_each(|r| *r = 0.0);
        self.prev_pot.clone_from(&snap.prev_pot);
        self.memory.clone_from(&snap.memory);
        self.last_ok.clone_from(&snap.last_ok);
        self.episode = snap.episode;
        self.episode_steps = snap.episode_steps;
        self.seed = Seed(snap.seed);
        self.autoreset_pending = snap.autoreset_pending;
        self.in_hidden = false;
        self.needs_reset = snap.needs_reset || self.m.is_none();
        self.info = StepInfo {
            status: Status::InGame,
            cycle: self.m.as_ref().map(|m| m.state().time).unwrap_or(0),
            episode: self.episode,
            episode_steps: self.episode_steps,
            last_action_ok: self.last_ok.clone(),
            reward_terms: vec![RewardTerms::default(); n],
            ..StepInfo::default()
        };
        Ok(())
    }

    /// The current observations (all agents, flat), as the last `reset`, `step` or `restore` left
    /// them.
    pub fn observation(&self) -> &[f32] {
        &self.obs
    }

    /// The info of the last `reset`, `step` or `restore`.
    pub fn info(&self) -> &StepInfo {
        &self.info
    }

    /// Writes every agent's observation of the current state into `self.obs`.
    fn observe(&mut self, pre_placement: bool) {
        let Some(m) = self.m.as_ref() else { return };
        let st = m.state();
        let cfg = m.config();
        let (own, other) = (self.obs_teammates(), self.obs_opponents());
        for (k, &i) in self.agent_idx.iter().enumerate() {
            if pre_placement {
                features::step0_first_offense(self.task.features, cfg, own, other, &mut self.feat)
            } else {
                features::extract(
                    self.task.features,
                    st,
                    cfg,
                    i,
                    self.last_ok[k],
                    &mut self.feat,
                )
            }
            let dst = &mut self.obs[k * self.obs_dim..(k + 1) * self.obs_dim];
            let n = self.feat.len().min(dst.len());
            dst[..n].copy_from_slice(&self.feat[..n]);
        }
    }

    fn obs_teammates(&self) -> usize {
        let side = self.agents.first().map(|a| a.side).unwrap_or(Side::Left);
        match side {
            Side::Left => self.roster.left.len().saturating_sub(1),
            Side::Right => self.roster.right.len().saturating_sub(1),
        }
    }

    fn obs_opponents(&self) -> usize {
        let side = self.agents.first().map(|a| a.side).unwrap_or(Side::Left);
        match side {
            Side::Left => self.roster.right.len(),
            Side::Right => self.roster.left.len(),
        }
    }

    /// Runs one server cycle with the agents' commands in `self.commands` (player-indexed) plus the
    /// NPCs'. Returns the referee message and whether the task's success rule fired.
    fn cycle(&mut self) -> Result<Option<RefereeMessage>, EnvError> {
        let m = self.m.as_mut().ok_or(EnvError::NeedsReset)?;
        for (k, (i, npc)) in self.npcs.iter_mut().enumerate() {
            self.commands[*i] = npc.act(m.state(), m.config(), *i, &mut self.npc_rngs[k]);
        }
        let before = self.recording.as_ref().map(|_| m.state().clone());
        let report = m.step(&self.commands)?;
        let mut msg = None;
        for e in report.events {
            match e {
                Event::Referee(r) => msg = Some(*r),
                Event::TrialStarted { .. } => {
                    for (_, npc) in self.npcs.iter_mut() {
                        npc.reset();
                    }
                }
                _ => {}
            }
        }
        if let (Some(log), Some(state_before)) = (self.recording.as_mut(), before) {
            log.push(CycleRecord {
                state_before,
                commands: self.commands.clone(),
                hidden: self.in_hidden,
                referee: msg,
            });
        }
        Ok(msg)
    }

    /// Records every server cycle (state, commands, referee message) until turned off; read the
    /// records with [`Env::take_cycle_log`]. Off by default (it clones the state every cycle).
    pub fn set_recording(&mut self, on: bool) {
        self.recording = if on {
            Some(self.recording.take().unwrap_or_default())
        } else {
            None
        };
    }

    /// The cycles recorded since the last call.
    pub fn take_cycle_log(&mut self) -> Vec<CycleRecord> {
        self.recording
            .as_mut()
            .map(std::mem::take)
            .unwrap_or_default()
    }

    /// Agent `k`'s index in `MatchState::players`.
    pub fn agent_index(&self, k: usize) -> Option<usize> {
        self.agent_idx.get(k).copied()
    }

    /// One agent step. `actions[k]` is agent `k`'s action ([`Env::agent_ids`] order).
    pub fn step(&mut self, actions: &[Action]) -> Result<Step<'_>, EnvError> {
        if self.m.is_none() || self.needs_reset {
            return Err(EnvError::NeedsReset);
        }
        if actions.len() != self.agents.len() {
            return Err(EnvError::ActionCount {
                expected: self.agents.len(),
                got: actions.len(),
            });
        }
        if self.m.as_ref().is_some_and(|m| m.state().referee.finished) {
            return Err(EnvError::Finished);
        }
        self.autoreset_pending = false;
        let n_players = self
            .m
            .as_ref()
            .map(|m| m.state().players.len())
            .unwrap_or(0);
        self.commands.clear();
        self.commands.resize(n_players, Command::NoOp);
        self.info.commands.clear();
        {
            let m = self.m.as_ref().ok_or(EnvError::NeedsReset)?;
            for (k, a) in actions.iter().enumerate() {
                let a = a.validate()?;
                let i = self.agent_idx[k];
                let (cmd, ok) = actions::to_command(a, m.state(), m.config(), i);
                self.commands[i] = cmd;
                self.last_ok[k] = ok;
                self.info.commands.push(cmd);
            }
        }
        let msg = self.cycle()?;
        self.episode_steps += 1;
        let mut status = Status::from_message(msg);
        let (cfg_success, st_done) = {
            let m = self.m.as_ref().ok_or(EnvError::NeedsReset)?;
            let kick = self.task.success == SuccessRule::Kickable
                && self
                    .agent_idx
                    .iter()
                    .any(|&i| skills::is_kickable(Body::new(m.state(), m.config(), i)));
            (kick, m.state().referee.finished)
        };
        if st_done {
            status = Status::ServerDown;
        }
        let task_end = cfg_success && !status.is_terminal();
        let success = match self.task.success {
            SuccessRule::Goal => status == Status::Goal,
            SuccessRule::Kickable => cfg_success,
        };
        let terminal = status.is_terminal() || task_end;
        // Observation and rewards of the state after the cycle.
        self.observe(false);
        let (scorer, opp_has_ball) = {
            let st = self
                .m
                .as_ref()
                .map(|m| m.state())
                .ok_or(EnvError::NeedsReset)?;
            let scorer = match msg {
                Some(RefereeMessage::Goal { unum }) => Some(unum),
                _ => None,
            };
            let opp = matches!(msg, Some(RefereeMessage::CapturedByDefense { .. }))
                || matches!(st.referee.holder, crate::sim::Holder::Player(id) if id.side == Side::Right)
                    && status == Status::CapturedByDefense;
            (scorer, opp)
        };
        self.now_pot.clear();
        for &me in &self.agent_idx {
            let m = self.m.as_ref().ok_or(EnvError::NeedsReset)?;
            self.now_pot.push(Potentials::of(m.state(), m.config(), me));
        }
        let truncated = matches!(status, Status::OutOfTime | Status::ServerDown);
        let terminated = terminal && !truncated;
        self.info.status = status;
        self.info.success = success;
        self.info.episode = self.episode;
        self.info.episode_steps = self.episode_steps;
        self.info.referee = msg;
        self.info.hidden_steps = 0;
        if let Some(v) = self.info.final_obs.take() {
            self.final_obs_spare = v;
        }
        self.info.last_action_ok.clone_from(&self.last_ok);
        if terminal {
            match self.task.step_mode {
                StepMode::Clean => self.needs_reset = true,
                StepMode::Hfo if status == Status::ServerDown => self.needs_reset = true,
                StepMode::Hfo => {
                    let mut v = std::mem::take(&mut self.final_obs_spare);
                    v.clear();
                    v.extend_from_slice(&self.obs);
                    self.info.final_obs = Some(v);
                    if task_end {
                        // The env ends the episode itself: the trainer places the next trial now.
                        if let Some(m) = self.m.as_mut() {
                            m.reset_field();
                        }
                    } else {
                        // HFO's 3 hidden NOOPs; the referee places the next trial on the first.
                        for k in 0..self.agents.len() {
                            self.last_ok[k] = false;
                        }
                        self.in_hidden = true;
                        for _ in 0..3 {
                            self.commands.iter_mut().for_each(|c| *c = Command::NoOp);
                            for &i in &self.agent_idx {
                                self.commands[i] = Command::Turn { moment: 0.0 };
                            }
                            let r = self.cycle();
                            if r.is_err() {
                                self.in_hidden = false;
                            }
                            r?;
                            self.info.hidden_steps += 1;
                        }
                        self.in_hidden = false;
                    }
                    self.episode += 1;
                    self.episode_steps = 0;
                    self.autoreset_pending = true;
                    self.last_ok.iter_mut().for_each(|v| *v = false);
                    self.observe(false);
                    if self.task.terminal_quirk {
                        // gym-soccer's Δ terms see the next episode's first state (hfo.md §6.3).
                        let m = self.m.as_ref().ok_or(EnvError::NeedsReset)?;
                        for (k, &me) in self.agent_idx.iter().enumerate() {
                            self.now_pot[k] = Potentials::of(m.state(), m.config(), me);
                        }
                    }
                }
            }
        }
        self.info.reward_terms.clear();
        for k in 0..self.agents.len() {
            let id = self.agents[k];
            let scorer_is_me = id.side == Side::Left && scorer == Some(id.unum as i32);
            let scorer_is_mate = id.side == Side::Left && scorer.is_some() && !scorer_is_me;
            let (terms, memory) = rewards::reward(&rewards::Transition {
                kind: self.task.reward,
                prev: self.prev_pot[k].as_ref(),
                now: &self.now_pot[k],
                status,
                scorer_is_me,
                scorer_is_mate,
                opponent_has_ball: opp_has_ball,
                memory: self.memory[k],
            });
            self.rewards[k] = terms.total as f32;
            self.info.reward_terms.push(terms);
            if terminal {
                self.prev_pot[k] = None;
                self.memory[k] = RewardMemory::default();
            } else {
                self.memory[k] = memory;
                self.prev_pot[k] = Some(self.now_pot[k]);
            }
        }
        self.info.cycle = self.m.as_ref().map(|m| m.state().time).unwrap_or(0);
        Ok(Step {
            obs: &self.obs,
            rewards: &self.rewards,
            terminated,
            truncated,
            info: &self.info,
        })
    }
}
