//! Task presets: HFO scenarios of the literature as typed configs.
//!
//! # How it works
//! A [`TaskConfig`] is everything an [`crate::hfo::Env`] needs: team sizes (agents and NPCs per
//! side), the feature set, the reward, the step semantics, the success rule, NPC settings and the
//! whole [`SimConfig`] (which carries HFO's referee parameters: frames per trial, untouched time,
//! ball range, offense on ball). [`TaskConfig::preset`] knows the named tasks; any of them can be
//! written to TOML with [`TaskConfig::to_toml`] and loaded back with [`TaskConfig::from_toml_str`].
//! Per-task differences live in these values, never in branches on the task's name.

use serde::{Deserialize, Serialize};

use crate::hfo::features::FeatureSet;
use crate::hfo::rewards::RewardKind;
use crate::sim::config::{HfoParams, SimConfig};

/// How `Env::step` maps onto server cycles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum StepMode {
    /// As HFO behaves: after a terminal status the call also runs the 3 hidden NOOP cycles (the new
    /// trial is placed one cycle after the terminal message), so the returned observation already
    /// belongs to the next episode; the first observation of a run is HFO's pre-placement world.
    #[default]
    Hfo,
    /// One call = one cycle; after a terminal step call `reset()`, which places the next trial at once.
    Clean,
}

/// When an episode counts as a success.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SuccessRule {
    /// HFO's GOAL status.
    #[default]
    Goal,
    /// The controlled agent gets the ball within its kickable area (go-to-ball); ends the episode.
    Kickable,
}

/// The goalie's no-op weakening (HA-PPO "easy 1v1", seed 000 Appendix E).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NpcParams {
    /// Probability that the goalie does nothing (`Dash(0)`, look at the ball) in a cycle. 0 = stock.
    pub goalie_noop_prob: f64,
    /// Use the seed code's draw instead (`rand() % 10 / 10 <= 0.3`: probability 0.4, whatever
    /// `goalie_noop_prob` says).
    pub goalie_noop_seed_code: bool,
    /// An extra error on the ball position the goalie perceives, m (standard deviation), on top of
    /// whatever `fullstate` gives. 0 (default) = none. (The former `goalie_view_prob`, a fitted
    /// chance of a fresh look per cycle, is gone: without `fullstate` the NPCs' perception is
    /// modelled, `agents::perception`.)
    pub goalie_ball_noise: f64,
}

impl Default for NpcParams {
    fn default() -> Self {
        NpcParams {
            goalie_noop_prob: 0.0,
            goalie_noop_seed_code: false,
            goalie_ball_noise: 0.0,
        }
    }
}

/// Everything that defines a task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskConfig {
    /// Preset name (informational).
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Controlled offense agents (1 in every preset).
    pub offense_agents: usize,
    /// Scripted offense teammates.
    pub offense_npcs: usize,
    /// Controlled defense agents.
    pub defense_agents: usize,
    /// Scripted defenders; the first is the goalie (HFO rule).
    pub defense_npcs: usize,
    /// HFO's `--agent-play-goalie`: the (first) controlled defense agent is the goalie (unum 1,
    /// may catch) and the scripted defenders take field slots. Needs a defense agent.
    pub agent_play_goalie: bool,
    /// Observation features.
    pub features: FeatureSet,
    /// Reward function.
    pub reward: RewardKind,
    /// Reproduce gym-soccer's terminal-step Δ quirk (score-goal/empty-goal only, `hfo` step mode).
    pub terminal_quirk: bool,
    /// Step semantics.
    pub step_mode: StepMode,
    /// Success rule.
    pub success: SuccessRule,
    /// HFO's `--fullstate` flag (`bin/HFO` sets `fullstate_l` and `fullstate_r`; HFO's librcsc fork
    /// then builds its world model from the full-state messages, `physics.md` §12.4). On: the
    /// scripted players (goalie, defenders, offense teammates) decide on the exact state. Off (HFO's
    /// default): they decide on what HFO's NPCs would perceive through see messages
    /// (`agents::perception`: view cone, see cycle, quantisation, librcsc's estimate between sees).
    /// The controlled agent's own features are full-state either way (the features are computed
    /// from the exact state, as the literature's `--fullstate` runs give them).
    pub fullstate: bool,
    /// NPC settings.
    pub npc: NpcParams,
    /// Server parameters, including the HFO referee's (`sim.hfo`).
    pub sim: SimConfig,
}

impl Default for TaskConfig {
    fn default() -> Self {
        TaskConfig::empty_goal()
    }
}

/// The names [`TaskConfig::preset`] accepts besides `NvM`.
pub const PRESETS: [&str; 6] = [
    "empty-goal",
    "against-keeper-easy",
    "against-keeper",
    "go-to-ball",
    "ball-to-goal",
    "penalty",
];

/// The HA-PPO / gym-soccer episode limits: 500 frames per trial, 100 untouched.
fn literature_hfo(ball_x: (f64, f64)) -> HfoParams {
    HfoParams {
        max_trial_time: 500,
        max_untouched_time: 100,
        ball_x_min: ball_x.0,
        ball_x_max: ball_x.1,
        ..HfoParams::default()
    }
}

impl TaskConfig {
    /// `empty-goal`: 1v0, ball x ∈ [0, 10.5] m, 500 frames, untouched 100, low-level features,
    /// the PA-DDPG (Hausknecht–Stone) reward (seed 000 Table VI).
    pub fn empty_goal() -> TaskConfig {
        TaskConfig {
            name: "empty-goal".into(),
            description:
                "1v0 empty goal (HA-PPO Table VI; gym-soccer SoccerEmptyGoal/ScoreGoal settings)"
                    .into(),
            offense_agents: 1,
            offense_npcs: 0,
            defense_agents: 0,
            defense_npcs: 0,
            agent_play_goalie: false,
            features: FeatureSet::Low,
            reward: RewardKind::HausknechtStone,
            terminal_quirk: false,
            step_mode: StepMode::Hfo,
            success: SuccessRule::Goal,
            fullstate: true,
            npc: NpcParams::default(),
            sim: SimConfig {
                hfo: literature_hfo((0.0, 0.2)),
                ..SimConfig::default()
            },
        }
    }

    /// A named preset: one of [`PRESETS`], or `NvM` (`2v1`, `4v4`, …).
    pub fn preset(name: &str) -> Option<TaskConfig> {
        let base = TaskConfig::empty_goal();
        let t = match name {
            "empty-goal" => base,
            "against-keeper-easy" | "against-keeper" => {
                let easy = name == "against-keeper-easy";
                TaskConfig {
                    name: name.into(),
                    description: if easy {
                        "1v1 vs the goalie that no-ops 30 % of its cycles, ball x 0.2–0.4 (HA-PPO easy 1v1)".into()
                    } else {
                        "1v1 vs the stock goalie, ball x 0.2–0.4 (HA-PPO difficult 1v1)".into()
                    },
                    defense_npcs: 1,
                    npc: NpcParams { goalie_noop_prob: if easy { 0.3 } else { 0.0 }, ..NpcParams::default() },
                    sim: SimConfig { hfo: literature_hfo((0.2, 0.4)), ..SimConfig::default() },
                    ..base
                }
            }
            "go-to-ball" => TaskConfig {
                name: name.into(),
                description: "1v0: reach the ball (seed 004 go-to-ball, eq. 3.1; 200-cycle timeout)".into(),
                reward: RewardKind::ThesisGoToBall,
                success: SuccessRule::Kickable,
                sim: SimConfig { hfo: HfoParams { max_trial_time: 200, max_untouched_time: 0, ..literature_hfo((0.0, 0.2)) }, ..SimConfig::default() },
                ..base
            },
            "ball-to-goal" => TaskConfig {
                name: name.into(),
                description: "1v0: reach the ball and score (seed 004 ball-to-goal, eq. 3.2; 200-cycle timeout)".into(),
                reward: RewardKind::ThesisBallToGoal,
                sim: SimConfig { hfo: HfoParams { max_trial_time: 200, ..literature_hfo((0.0, 0.2)) }, ..SimConfig::default() },
                ..base
            },
            "penalty" => TaskConfig {
                name: name.into(),
                description: "1v1 penalty: attacker on the ball 11 m out, goalie on the line (seed 004 eq. 3.4)".into(),
                defense_npcs: 1,
                reward: RewardKind::ThesisPenalty,
                sim: SimConfig {
                    hfo: HfoParams {
                        max_trial_time: 200,
                        max_untouched_time: 100,
                        offense_on_ball: 1,
                        ball_x_min: 41.5 / 52.5,
                        ball_x_max: 41.5 / 52.5,
                        ball_y_min: 0.0,
                        ball_y_max: 0.0,
                        ..HfoParams::default()
                    },
                    ..SimConfig::default()
                },
                ..base
            },
            other => {
                let (n, m) = other.split_once('v')?;
                let (n, m): (usize, usize) = (n.parse().ok()?, m.parse().ok()?);
                if !(1..=10).contains(&n) || m > 11 {
                    return None;
                }
                TaskConfig {
                    name: other.into(),
                    description: format!(
                        "{n}v{m}: the agent plus {} scripted teammates against {m} scripted defenders (goalie first), HFO defaults (no --fullstate)",
                        n - 1
                    ),
                    offense_npcs: n - 1,
                    defense_npcs: m,
                    fullstate: false,
                    sim: SimConfig::default(),
                    ..base
                }
            }
        };
        Some(t)
    }

    /// Parses a task from TOML (fields not named keep the `empty-goal` defaults). A `preset = "…"` key
    /// is not supported: write the whole task (e.g. from `halffield tasks --toml NAME`).
    pub fn from_toml_str(text: &str) -> Result<TaskConfig, String> {
        let t: TaskConfig = toml::from_str(text).map_err(|e| e.to_string())?;
        t.validate()?;
        Ok(t)
    }

    /// The task as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks team sizes and the sim config.
    pub fn validate(&self) -> Result<(), String> {
        let off = self.offense_agents + self.offense_npcs;
        let def = self.defense_agents + self.defense_npcs;
        if !(1..=10).contains(&off) {
            return Err(format!("offense agents + NPCs must be 1–10, got {off}"));
        }
        if def > 11 {
            return Err(format!("defense agents + NPCs must be 0–11, got {def}"));
        }
        if self.offense_agents + self.defense_agents == 0 {
            return Err("a task needs at least one controlled agent".into());
        }
        if self.agent_play_goalie && self.defense_agents == 0 {
            return Err("agent_play_goalie needs at least one defense agent (HFO's rule)".into());
        }
        if !(0.0..=1.0).contains(&self.npc.goalie_noop_prob) {
            return Err(format!(
                "npc.goalie_noop_prob must be in [0, 1], got {}",
                self.npc.goalie_noop_prob
            ));
        }
        if !(self.npc.goalie_ball_noise >= 0.0 && self.npc.goalie_ball_noise.is_finite()) {
            return Err(format!(
                "npc.goalie_ball_noise must be finite and ≥ 0, got {}",
                self.npc.goalie_ball_noise
            ));
        }
        self.sim.validate().map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_exist_and_roundtrip_through_toml() {
        for name in PRESETS
            .iter()
            .copied()
            .chain(["1v1", "2v1", "2v2", "3v3", "4v4"])
        {
            let t = TaskConfig::preset(name).unwrap();
            t.validate().unwrap();
            assert_eq!(
                TaskConfig::from_toml_str(&t.to_toml()).unwrap(),
                t,
                "{name}"
            );
        }
        assert!(TaskConfig::preset("11v0").is_none());
        assert!(TaskConfig::preset("nonsense").is_none());
        assert_eq!(
            TaskConfig::preset("against-keeper-easy")
                .unwrap()
                .npc
                .goalie_noop_prob,
            0.3
        );
        assert_eq!(TaskConfig::preset("4v4").unwrap().offense_npcs, 3);
    }

    #[test]
    fn invalid_task_toml_is_an_error() {
        assert!(TaskConfig::from_toml_str("offense_agents = 0\n").is_err());
        assert!(TaskConfig::from_toml_str("reward = \"bogus\"\n").is_err());
    }
}
