//! The one episode loop: policies act, the env steps, a callback sees every step.
//!
//! # How it works
//! 1. [`Rollout::start`] resets the env from a seed (a new match) and draws the policies'
//!    randomness from that seed's `Policy` stream, so a rollout is a pure function of
//!    (task, policies, seed).
//! 2. [`Rollout::step`] builds each controlled agent's [`PolicyInput`] (the one place that does),
//!    asks for its action, steps the env and keeps the observation for the next step. With
//!    [`Controls::FirstAgent`] only agent 0 acts and the others NOOP (the papers' evaluation
//!    protocol); with [`Controls::AllAgents`] every controlled agent acts.
//! 3. After a step that ends an episode (terminated *or* truncated, which stay apart in
//!    [`StepView`]), the next step first starts the next trial when the task's step mode is
//!    `Clean` (with `Hfo` the env has already begun it). A `SERVER_DOWN` status (the run's trial
//!    limit) ends the rollout.
//! 4. [`Rollout::run`] repeats steps until a number of episodes has ended, calling the callback
//!    after each. `eval`, `record`, the viewer's live session and the training report all run
//!    through this loop, so they agree on every one of these rules.

use crate::agents::{Policy, PolicyInput};
use crate::hfo::{Action, CycleRecord, Env, EnvError, Status, StepInfo, StepMode};
use crate::seed::{Rng, Seed, Stream};

/// Which of the env's controlled agents the policy drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Controls {
    /// Agent 0 acts; any other controlled agent sends NOOP.
    FirstAgent,
    /// Every controlled agent acts.
    AllAgents,
}

/// What the rollout shows its callback after a step.
pub struct StepView<'a> {
    /// The env after the step (its state is the next episode's first state after an `hfo`
    /// autoreset).
    pub env: &'a Env,
    /// Episodes that had ended before this step (the 0-based index of the step's episode).
    pub episode: u64,
    /// Steps of this episode so far, this one included.
    pub episode_step: u64,
    /// The cycles this step ran (empty unless cycle recording is on).
    pub cycles: Vec<CycleRecord>,
    /// The actions sent, one per controlled agent.
    pub actions: &'a [Action],
    /// The rewards, one per controlled agent.
    pub rewards: &'a [f32],
    /// The episode ended in a terminal state.
    pub terminated: bool,
    /// The episode was cut (time limit).
    pub truncated: bool,
    /// The step's info (status, success, reward terms).
    pub info: &'a StepInfo,
}

impl StepView<'_> {
    /// The step ended its episode (terminated or truncated).
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// An episode loop in progress over an env it does not own (see the module doc).
pub struct Rollout {
    obs: Vec<f32>,
    actions: Vec<Action>,
    rewards: Vec<f32>,
    info: StepInfo,
    rng: Rng,
    controls: Controls,
    record_cycles: bool,
    episodes_done: u64,
    episode_step: u64,
    /// The last step ended an episode and the next trial has not been started yet.
    pending_reset: bool,
    server_down: bool,
}

impl Rollout {
    /// Resets `env` from `seed` and prepares the loop. `record_cycles` turns on the env's
    /// per-cycle log, handed to the callback as [`StepView::cycles`].
    pub fn start(
        env: &mut Env,
        seed: u64,
        controls: Controls,
        record_cycles: bool,
    ) -> Result<Rollout, EnvError> {
        env.set_recording(record_cycles);
        let n = env.agent_ids().len();
        let (obs, info) = env.reset(Some(seed))?;
        Ok(Rollout {
            obs: obs.to_vec(),
            actions: vec![Action::NoOp; n],
            rewards: vec![0.0; n],
            info: info.clone(),
            rng: Seed(seed).stream(Stream::Policy, 0),
            controls,
            record_cycles,
            episodes_done: 0,
            episode_step: 0,
            pending_reset: false,
            server_down: false,
        })
    }

    /// The current observations, `obs_dim` values per controlled agent.
    pub fn obs(&self) -> &[f32] {
        &self.obs
    }

    /// The last actions sent.
    pub fn actions(&self) -> &[Action] {
        &self.actions
    }

    /// The last step's info (the reset's before the first step).
    pub fn info(&self) -> &StepInfo {
        &self.info
    }

    /// Episodes ended so far.
    pub fn episodes_done(&self) -> u64 {
        self.episodes_done
    }

    /// The run is over (`SERVER_DOWN`): further steps are refused.
    pub fn server_down(&self) -> bool {
        self.server_down
    }

    /// One agent step. `act(k, input, rng)` gives controlled agent `k`'s action.
    pub fn step<'a>(
        &'a mut self,
        env: &'a mut Env,
        act: &mut dyn FnMut(usize, &PolicyInput<'_>, &mut Rng) -> Action,
    ) -> Result<StepView<'a>, EnvError> {
        if self.server_down {
            return Err(EnvError::NeedsReset);
        }
        if self.pending_reset {
            self.pending_reset = false;
            if env.task().step_mode == StepMode::Clean {
                let (obs, info) = env.reset(None)?;
                self.obs.copy_from_slice(obs);
                self.info.clone_from(info);
            }
        }
        let dim = env.obs_dim();
        for k in 0..self.actions.len() {
            self.actions[k] = if k == 0 || self.controls == Controls::AllAgents {
                let input = PolicyInput::for_agent(env, k, &self.obs[k * dim..(k + 1) * dim])?;
                act(k, &input, &mut self.rng)
            } else {
                Action::NoOp
            };
        }
        let (terminated, truncated) = {
            let s = env.step(&self.actions)?;
            self.obs.copy_from_slice(s.obs);
            self.rewards.copy_from_slice(s.rewards);
            self.info.clone_from(s.info);
            (s.terminated, s.truncated)
        };
        let cycles = if self.record_cycles {
            env.take_cycle_log()
        } else {
            Vec::new()
        };
        self.episode_step += 1;
        let view = StepView {
            env,
            episode: self.episodes_done,
            episode_step: self.episode_step,
            cycles,
            actions: &self.actions,
            rewards: &self.rewards,
            terminated,
            truncated,
            info: &self.info,
        };
        if terminated || truncated {
            self.episodes_done += 1;
            self.episode_step = 0;
            self.pending_reset = true;
            self.server_down = self.info.status == Status::ServerDown;
        }
        Ok(view)
    }

    /// Steps `policy` until `episodes` more episodes have ended (or the run is over), calling
    /// `f` after every step. Returns the number of episodes that ended.
    pub fn run(
        &mut self,
        env: &mut Env,
        policy: &mut dyn Policy,
        episodes: u64,
        mut f: impl FnMut(StepView<'_>),
    ) -> Result<u64, EnvError> {
        let target = self.episodes_done.saturating_add(episodes);
        let start = self.episodes_done;
        while self.episodes_done < target && !self.server_down {
            let view = self.step(env, &mut |_, input, rng| policy.act(input, rng))?;
            f(view);
        }
        Ok(self.episodes_done - start)
    }
}

/// Runs `episodes` episodes of `policy` on `env` from `seed` (see the module doc), calling `f`
/// after every step; returns the number of episodes that ended.
pub fn rollout(
    env: &mut Env,
    policy: &mut dyn Policy,
    controls: Controls,
    episodes: u64,
    seed: u64,
    record_cycles: bool,
    f: impl FnMut(StepView<'_>),
) -> Result<u64, EnvError> {
    Rollout::start(env, seed, controls, record_cycles)?.run(env, policy, episodes, f)
}
