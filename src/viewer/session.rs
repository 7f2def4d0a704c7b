//! What the viewer shows: a live match (env + policies) or a recording, behind one interface.
//!
//! # How it works
//! 1. [`LiveSession`] runs an [`Env`] with the Agent2D-like NPCs ([`Env::new`]) and one
//!    built-in policy per side, stepping like `halffield record` does (one policy RNG stream,
//!    HFO's autoreset, a clean reset in `clean` step mode), and keeps the last step's info for
//!    the panels and a [`ScoreTally`].
//! 2. [`ReplaySession`] holds a [`Recording`] and shows the cycle under the controller's cursor.
//!    A recording keeps states, actions, statuses and total rewards, not observations: the
//!    observation is recomputed from the state with the task's feature extractor.
//! 3. Both feed a [`Track`]: the recent states (for trails) and the running position heatmap,
//!    rebuilt from the start when a replay scrubs backwards.

use std::path::Path;

use crate::agents::{self, Controls, Policy, Rollout};
use crate::hfo::features::{self, FeatureInfo, feature_names};
use crate::hfo::{Env, FeatureSet, Status, TaskConfig};
use crate::logs::recording::Recording;
use crate::render::heatmap::Heatmap;
use crate::sim::config::SimConfig;
use crate::sim::state::{MatchState, PlayerId, Side};
use crate::viewer::controller::{Controller, Tick};
use crate::viewer::panels::{ActionSummary, Panel, ScoreTally, feature_rows, reward_rows};
use crate::viewer::{Source, ViewerError};

/// Cycles of history kept for trails.
pub const TRAIL_CYCLES: usize = 30;

/// Heatmap bin size, m.
const HEATMAP_BIN: f64 = 1.0;

/// Recent states and the running heatmap of one tracked player (or the ball).
#[derive(Clone, Debug)]
pub struct Track {
    history: Vec<MatchState>,
    heatmap: Heatmap,
    who: Option<PlayerId>,
}

impl Track {
    /// An empty track of `who` (`None`: the ball).
    pub fn new(who: Option<PlayerId>) -> Track {
        Track {
            history: Vec::with_capacity(TRAIL_CYCLES + 2),
            heatmap: Heatmap::new(HEATMAP_BIN),
            who,
        }
    }

    /// Adds a state to the trail (dropping the oldest) and to the heatmap.
    pub fn push(&mut self, state: &MatchState) {
        if self.history.len() > TRAIL_CYCLES {
            self.history.remove(0);
        }
        self.history.push(state.clone());
        let pos = match self.who {
            Some(id) => state.player(id).map(|p| p.pos),
            None => Some(state.ball.pos),
        };
        if let Some(p) = pos {
            self.heatmap.add_point(p);
        }
    }

    /// Forgets the trail (a new episode: no line from the last one's end).
    pub fn cut(&mut self) {
        self.history.clear();
    }

    /// The recent states, oldest first.
    pub fn history(&self) -> &[MatchState] {
        &self.history
    }

    /// The heatmap so far.
    pub fn heatmap(&self) -> &Heatmap {
        &self.heatmap
    }
}

/// "offense 11" / "defense 1".
fn agent_label(id: PlayerId) -> String {
    let side = match id.side {
        Side::Left => "offense",
        Side::Right => "defense",
    };
    format!("{side} {}", id.unum)
}

/// A built-in policy by name, or a trained agent from `checkpoint:PATH` (stochastic, its
/// observation normaliser frozen), which must see observations `obs_dim` wide.
fn builtin(name: &str, obs_dim: usize) -> Result<Box<dyn Policy>, ViewerError> {
    if let Some(path) = name.strip_prefix("checkpoint:") {
        #[cfg(feature = "learn")]
        {
            let bad = |e: String| ViewerError::Checkpoint(path.to_string(), e);
            let ck = crate::learn::checkpoint::Checkpoint::load(std::path::Path::new(path))
                .map_err(|e| bad(e.to_string()))?;
            if ck.agent.obs_dim() != obs_dim {
                return Err(bad(format!(
                    "trained on observations {} wide, this task's are {obs_dim} (task `{}`)",
                    ck.agent.obs_dim(),
                    ck.task.name
                )));
            }
            return Ok(Box::new(crate::learn::agent::LearnedPolicy::new(
                ck.agent, false,
            )));
        }
        #[cfg(not(feature = "learn"))]
        {
            let _ = obs_dim;
            return Err(ViewerError::Checkpoint(
                path.to_string(),
                "built without the `learn` feature".into(),
            ));
        }
    }
    agents::builtin(name).ok_or_else(|| ViewerError::Policy(name.to_string()))
}

/// A live match: env, one policy per controlled agent, and what the panels need.
pub struct LiveSession {
    task: TaskConfig,
    offense: String,
    defense: String,
    env: Env,
    policies: Vec<Box<dyn Policy>>,
    /// The episode loop (observations, last actions and info, the policies' random stream).
    rollout: Rollout,
    names: Vec<FeatureInfo>,
    tally: ScoreTally,
    track: Track,
    seed: u64,
}

impl LiveSession {
    /// `task` with the `offense` policy on offense agents and `defense` on defense agents, from
    /// `seed`.
    pub fn new(
        task: TaskConfig,
        offense: &str,
        defense: &str,
        seed: u64,
    ) -> Result<LiveSession, ViewerError> {
        let mut env = Env::new(task.clone())?;
        let policies = env
            .agent_ids()
            .iter()
            .map(|id| {
                builtin(
                    if id.side == Side::Left {
                        offense
                    } else {
                        defense
                    },
                    env.obs_dim(),
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let spec = env.observation_spec();
        let names = feature_names(spec.set, spec.teammates, spec.opponents);
        let rollout = Rollout::start(&mut env, seed, Controls::AllAgents, false)?;
        let mut s = LiveSession {
            track: Track::new(env.agent_ids().first().copied()),
            task,
            offense: offense.into(),
            defense: defense.into(),
            env,
            policies,
            rollout,
            names,
            tally: ScoreTally::default(),
            seed,
        };
        s.reset(seed)?;
        Ok(s)
    }

    /// The task.
    pub fn task(&self) -> &TaskConfig {
        &self.task
    }

    /// Offense policy name.
    pub fn offense(&self) -> &str {
        &self.offense
    }

    /// Defense policy name.
    pub fn defense(&self) -> &str {
        &self.defense
    }

    /// Seed of the current match.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// A new match from `seed` (the tally and heatmap carry on).
    pub fn reset(&mut self, seed: u64) -> Result<(), ViewerError> {
        self.seed = seed;
        self.rollout = Rollout::start(&mut self.env, seed, Controls::AllAgents, false)?;
        self.track.cut();
        if let Some(st) = self.env.state() {
            self.track.push(st);
        }
        Ok(())
    }

    /// The state shown.
    pub fn state(&self) -> Option<&MatchState> {
        self.env.state()
    }

    /// Trail and heatmap.
    pub fn track(&self) -> &Track {
        &self.track
    }

    /// Server parameters.
    pub fn config(&self) -> &SimConfig {
        &self.task.sim
    }

    /// Runs `steps` agent steps.
    pub fn run(&mut self, steps: u32) -> Result<(), ViewerError> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    fn step(&mut self) -> Result<(), ViewerError> {
        let policies = &mut self.policies;
        let v = self.rollout.step(&mut self.env, &mut |k, input, rng| {
            policies[k].act(input, rng)
        })?;
        let (done, status, success) = (v.done(), v.info.status, v.info.success);
        let finished = v.env.state().is_some_and(|s| s.referee.finished);
        if done {
            self.tally.record(status, success);
            self.track.cut();
            if status == Status::ServerDown || finished {
                // The run's trial limit: carry on with a fresh match.
                self.reset(self.seed.wrapping_add(1))?;
                return Ok(());
            }
        }
        if let Some(st) = self.env.state() {
            self.track.push(st);
        }
        Ok(())
    }

    /// Panel data for agent `k`.
    pub fn panel(&self, k: usize) -> Panel {
        let dim = self.env.obs_dim();
        let id = self.env.agent_ids().get(k).copied();
        Panel {
            cycle: self.state().map_or(0, |s| s.time),
            episode: self.rollout.info().episode,
            episode_step: self.rollout.info().episode_steps,
            status: self.rollout.info().status,
            tally: self.tally.clone(),
            agent: id.map(agent_label),
            features: self
                .rollout
                .obs()
                .get(k * dim..(k + 1) * dim)
                .map(|o| feature_rows(&self.names, o))
                .unwrap_or_default(),
            action: id.and(self.rollout.actions().get(k)).map(ActionSummary::of),
            rewards: self
                .rollout
                .info()
                .reward_terms
                .get(k)
                .map(reward_rows)
                .unwrap_or_default(),
        }
    }

    /// Number of controlled agents.
    pub fn agents(&self) -> usize {
        self.env.agent_ids().len()
    }
}

/// A recording shown at a cursor.
pub struct ReplaySession {
    rec: Recording,
    agent_ids: Vec<PlayerId>,
    names: Vec<FeatureInfo>,
    set: FeatureSet,
    track: Track,
    /// Timeline position the track has been built up to (inclusive).
    tracked: Option<usize>,
}

impl ReplaySession {
    /// Reads a recording (`halffield record`).
    pub fn open(path: &Path) -> Result<ReplaySession, ViewerError> {
        if !path.exists() {
            return Err(ViewerError::MissingRecording(path.to_path_buf()));
        }
        let rec = Recording::read_jsonl(path)?;
        ReplaySession::new(rec)
    }

    /// A replay of an in-memory recording.
    pub fn new(rec: Recording) -> Result<ReplaySession, ViewerError> {
        let env = Env::new(rec.header.task.clone())?;
        let spec = env.observation_spec();
        Ok(ReplaySession {
            agent_ids: env.agent_ids().to_vec(),
            names: feature_names(spec.set, spec.teammates, spec.opponents),
            set: spec.set,
            track: Track::new(env.agent_ids().first().copied()),
            tracked: None,
            rec,
        })
    }

    /// The recording.
    pub fn recording(&self) -> &Recording {
        &self.rec
    }

    /// Cycles per episode (for the controller's timeline).
    pub fn episode_lengths(&self) -> Vec<usize> {
        self.rec.episodes.iter().map(|e| e.cycles.len()).collect()
    }

    /// Server parameters.
    pub fn config(&self) -> &SimConfig {
        &self.rec.header.task.sim
    }

    /// (episode, cycle) of a timeline position.
    fn locate(&self, pos: usize) -> Option<(usize, usize)> {
        let mut left = pos;
        for (e, ep) in self.rec.episodes.iter().enumerate() {
            if left < ep.cycles.len() {
                return Some((e, left));
            }
            left -= ep.cycles.len();
        }
        None
    }

    /// The state at timeline position `pos`.
    pub fn state(&self, pos: usize) -> Option<&MatchState> {
        let (e, c) = self.locate(pos)?;
        Some(&self.rec.episodes[e].cycles[c].state)
    }

    /// Brings the trail and heatmap to `pos`: forward incrementally, backward from the start.
    pub fn seek(&mut self, pos: usize) {
        let from = match self.tracked {
            Some(t) if t == pos => return,
            Some(t) if t < pos => t + 1,
            _ => {
                self.track = Track::new(self.agent_ids.first().copied());
                0
            }
        };
        // Only the last TRAIL_CYCLES states matter for the trail, but every one for the heatmap.
        for p in from..=pos {
            let Some((e, c)) = self.locate(p) else { break };
            if c == 0 {
                self.track.cut();
            }
            self.track.push(&self.rec.episodes[e].cycles[c].state);
        }
        self.tracked = Some(pos);
    }

    /// Trail and heatmap (as of the last [`ReplaySession::seek`]).
    pub fn track(&self) -> &Track {
        &self.track
    }

    /// Panel data for agent `k` at timeline position `pos`.
    pub fn panel(&self, pos: usize, k: usize) -> Panel {
        let Some((e, c)) = self.locate(pos) else {
            return Panel::default();
        };
        let ep = &self.rec.episodes[e];
        let state = &ep.cycles[c].state;
        // Agent step of this cycle: one per visible cycle (hidden ones belong to the last step).
        let visible = ep.cycles[..=c].iter().filter(|x| !x.hidden).count();
        let step = ep.steps.get(
            visible
                .saturating_sub(1)
                .min(ep.steps.len().saturating_sub(1)),
        );
        let mut tally = ScoreTally::default();
        for done in &self.rec.episodes[..e] {
            tally.record(done.status, done.success);
        }
        if c + 1 == ep.cycles.len() {
            tally.record(ep.status, ep.success);
        }
        let id = self.agent_ids.get(k).copied();
        let features = match id.and_then(|id| state.index_of(id)) {
            Some(i) => {
                let mut out = Vec::new();
                features::extract(self.set, state, self.config(), i, false, &mut out);
                feature_rows(&self.names, &out)
            }
            None => Vec::new(),
        };
        Panel {
            cycle: state.time,
            episode: e as u64,
            episode_step: visible as u64,
            status: step.map_or(Status::InGame, |s| s.status),
            tally,
            agent: id.map(agent_label),
            features,
            action: step.and_then(|s| s.actions.get(k)).map(ActionSummary::of),
            rewards: step
                .and_then(|s| s.rewards.get(k))
                .map(|&r| vec![("total", r as f64)])
                .unwrap_or_default(),
        }
    }

    /// Number of controlled agents.
    pub fn agents(&self) -> usize {
        self.agent_ids.len()
    }
}

/// A live match or a replay.
pub enum Session {
    /// Live.
    Live(Box<LiveSession>),
    /// Replay.
    Replay(Box<ReplaySession>),
}

impl Session {
    /// Builds what `source` asks for (no window needed).
    pub fn open(source: &Source) -> Result<Session, ViewerError> {
        Ok(match source {
            Source::Live {
                task,
                offense,
                defense,
                seed,
            } => Session::Live(Box::new(LiveSession::new(
                (**task).clone(),
                offense,
                defense,
                *seed,
            )?)),
            Source::Replay(path) => Session::Replay(Box::new(ReplaySession::open(path)?)),
        })
    }

    /// The controller that drives this session.
    pub fn controller(&self) -> Controller {
        match self {
            Session::Live(l) => Controller::live(l.seed()),
            Session::Replay(r) => Controller::replay(&r.episode_lengths()),
        }
    }

    /// Applies one frame's [`Tick`]: live, reset and run; replay, follow the cursor.
    pub fn advance(&mut self, tick: Tick, controller: &Controller) -> Result<(), ViewerError> {
        match self {
            Session::Live(l) => {
                if let Some(seed) = tick.reset {
                    l.reset(seed)?;
                }
                l.run(tick.cycles)
            }
            Session::Replay(r) => {
                if let Some(t) = controller.timeline() {
                    r.seek(t.cursor());
                }
                Ok(())
            }
        }
    }

    /// Trail and heatmap.
    pub fn track(&self) -> &Track {
        match self {
            Session::Live(l) => l.track(),
            Session::Replay(r) => r.track(),
        }
    }

    /// Server parameters.
    pub fn config(&self) -> &SimConfig {
        match self {
            Session::Live(l) => l.config(),
            Session::Replay(r) => r.config(),
        }
    }

    /// Number of controlled agents.
    pub fn agents(&self) -> usize {
        match self {
            Session::Live(l) => l.agents(),
            Session::Replay(r) => r.agents(),
        }
    }

    /// Panel data for agent `k`.
    pub fn panel(&self, controller: &Controller, k: usize) -> Panel {
        match self {
            Session::Live(l) => l.panel(k),
            Session::Replay(r) => r.panel(controller.timeline().map_or(0, |t| t.cursor()), k),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn live_session_steps_and_tallies() {
        let task = TaskConfig::preset("empty-goal").expect("preset");
        let mut s = LiveSession::new(task, "chase", "chase", 1).expect("session");
        let t0 = s.state().unwrap().time;
        s.run(5).unwrap();
        assert!(s.state().unwrap().time > t0);
        let p = s.panel(0);
        assert_eq!(p.agent.as_deref(), Some("offense 11"));
        assert!(!p.features.is_empty());
        assert_eq!(p.action.as_ref().map(|a| a.name), Some("DASH"));
        assert_eq!(p.rewards.last().map(|r| r.0), Some("total"));
        // Chase scores on the empty goal within a few hundred steps.
        s.run(400).unwrap();
        assert!(s.panel(0).tally.episodes >= 1);
        assert!(s.track().history().len() <= TRAIL_CYCLES + 1);
        assert!(s.track().heatmap().samples > 0);
        s.reset(9).unwrap();
        assert_eq!(s.seed(), 9);
        assert!(matches!(
            LiveSession::new(TaskConfig::empty_goal(), "nope", "chase", 0),
            Err(ViewerError::Policy(_))
        ));
    }

    #[test]
    fn replay_session_follows_the_cursor() {
        let task = TaskConfig::preset("empty-goal").expect("preset");
        let rec = crate::logs::recording::record(task, "chase", 2, 0, |_| {}).expect("record");
        let total: usize = rec.episodes.iter().map(|e| e.cycles.len()).sum();
        let mut r = ReplaySession::new(rec).expect("replay");
        assert_eq!(r.episode_lengths().iter().sum::<usize>(), total);
        r.seek(total - 1);
        let end = r.panel(total - 1, 0);
        assert_eq!(end.tally.episodes, 2);
        assert_eq!(end.episode, 1);
        assert!(!end.features.is_empty());
        assert!(end.action.is_some());
        assert_eq!(r.track().heatmap().samples, total as u64);
        // Back to the start: rebuilt, not accumulated.
        r.seek(0);
        assert_eq!(r.track().heatmap().samples, 1);
        assert_eq!(r.panel(0, 0).tally.episodes, 0);
        assert!(r.state(total).is_none());
        assert_eq!(r.panel(total, 0), Panel::default());
    }

    #[test]
    fn a_missing_recording_is_a_clear_error() {
        let e = ReplaySession::open(Path::new("/nonexistent/rec.jsonl"))
            .err()
            .expect("error");
        assert!(e.to_string().contains("/nonexistent/rec.jsonl"), "{e}");
    }

    /// `checkpoint:PATH` policies: a missing file is a clear error naming it, not a panic.
    #[test]
    fn a_checkpoint_policy_that_cannot_load_is_a_clear_error() {
        let e = LiveSession::new(
            TaskConfig::empty_goal(),
            "checkpoint:/nonexistent/latest.json",
            "chase",
            0,
        )
        .err()
        .expect("error");
        assert!(matches!(e, ViewerError::Checkpoint(..)), "{e}");
        assert!(e.to_string().contains("/nonexistent/latest.json"), "{e}");
    }
}
