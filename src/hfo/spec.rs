//! Observation and action specs, queryable before the first reset (envpool style).
//!
//! # How it works
//! [`ObservationSpec`] gives the shape and bounds of one agent's observation; [`ActionSpec`] the
//! parameterized action space: a discrete choice plus, per choice, a parameter vector with bounds
//! (and a mask telling learners which parameter slots belong to which choice). [`ActionSpec::decode`]
//! maps a (choice, flat parameter vector) pair back to an [`Action`]; [`ActionSpec::decode_unit`]
//! does the same from parameters in [−1, 1] (`value = low + (x + 1)/2·(high − low)`, the MP-DQN /
//! gym-soccer scaling of hfo.md §7).

use serde::{Deserialize, Serialize};

use crate::hfo::actions::Action;
use crate::hfo::features::{self, FeatureSet};

/// Shape and bounds of one agent's observation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObservationSpec {
    /// Feature set.
    pub set: FeatureSet,
    /// Number of values.
    pub dim: usize,
    /// Lower bound of every value (−1 for low level; −2 marks invalid high-level values).
    pub low: f32,
    /// Upper bound.
    pub high: f32,
    /// Teammates in the vector.
    pub teammates: usize,
    /// Opponents in the vector.
    pub opponents: usize,
}

impl ObservationSpec {
    /// The spec of a feature set for T teammates and O opponents.
    pub fn new(set: FeatureSet, teammates: usize, opponents: usize) -> ObservationSpec {
        let (low, high) = match set {
            FeatureSet::Low => (-1.0, 1.0),
            // Invalid values are −2; unums are raw integers up to 11.
            FeatureSet::High => (-2.0, 11.0),
            // Metres (seed 004 §3.3.1), un-normalised.
            FeatureSet::Gtb | FeatureSet::Btg | FeatureSet::Bgopp => {
                (-features::THESIS_BOUND, features::THESIS_BOUND)
            }
        };
        ObservationSpec {
            set,
            dim: features::feature_count(set, teammates, opponents),
            low,
            high,
            teammates,
            opponents,
        }
    }

    /// Whether every value of `obs` lies within the bounds.
    pub fn contains(&self, obs: &[f32]) -> bool {
        obs.len() == self.dim
            && obs
                .iter()
                .all(|v| v.is_finite() && *v >= self.low - 1e-6 && *v <= self.high + 1e-6)
    }
}

/// One parameter of an action.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParamSpec {
    /// Name.
    pub name: String,
    /// Lower bound.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
}

/// One discrete choice with its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionChoice {
    /// HFO name (`DASH`, …).
    pub name: String,
    /// Parameters, in order.
    pub params: Vec<ParamSpec>,
}

/// A parameterized action space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionSpec {
    /// The discrete choices.
    pub choices: Vec<ActionChoice>,
}

fn p(name: &str, low: f64, high: f64) -> ParamSpec {
    ParamSpec {
        name: name.into(),
        low,
        high,
    }
}

impl ActionSpec {
    /// The low-level space of the HA-PPO paper and gym-soccer: DASH(power, direction), TURN(direction),
    /// KICK(power, direction). Dash power is [0, 100] as gym-soccer restricts it.
    pub fn hfo_low_level() -> ActionSpec {
        ActionSpec {
            choices: vec![
                ActionChoice {
                    name: "DASH".into(),
                    params: vec![p("power", 0.0, 100.0), p("direction", -180.0, 180.0)],
                },
                ActionChoice {
                    name: "TURN".into(),
                    params: vec![p("direction", -180.0, 180.0)],
                },
                ActionChoice {
                    name: "KICK".into(),
                    params: vec![p("power", 0.0, 100.0), p("direction", -180.0, 180.0)],
                },
            ],
        }
    }

    /// A mid-level space: KICK_TO(x, y, speed), MOVE_TO(x, y), DRIBBLE_TO(x, y), INTERCEPT.
    pub fn hfo_mid_level() -> ActionSpec {
        ActionSpec {
            choices: vec![
                ActionChoice {
                    name: "KICK_TO".into(),
                    params: vec![p("x", -1.0, 1.0), p("y", -1.0, 1.0), p("speed", 0.0, 3.0)],
                },
                ActionChoice {
                    name: "MOVE_TO".into(),
                    params: vec![p("x", -1.0, 1.0), p("y", -1.0, 1.0)],
                },
                ActionChoice {
                    name: "DRIBBLE_TO".into(),
                    params: vec![p("x", -1.0, 1.0), p("y", -1.0, 1.0)],
                },
                ActionChoice {
                    name: "INTERCEPT".into(),
                    params: vec![],
                },
            ],
        }
    }

    /// Total number of parameter slots (the flat vector of gym-soccer / MP-DQN).
    pub fn param_len(&self) -> usize {
        self.choices.iter().map(|c| c.params.len()).sum()
    }

    /// Offset of choice `k`'s parameters in the flat vector.
    pub fn param_offset(&self, k: usize) -> usize {
        self.choices[..k].iter().map(|c| c.params.len()).sum()
    }

    /// Mask of the flat parameter slots that belong to choice `k`.
    pub fn param_mask(&self, k: usize) -> Vec<bool> {
        let mut m = vec![false; self.param_len()];
        let o = self.param_offset(k);
        for i in 0..self.choices[k].params.len() {
            m[o + i] = true;
        }
        m
    }

    /// The action for choice `k` with the flat parameter vector `params` (only choice `k`'s slots
    /// are read). Unknown `k` gives `None`.
    pub fn decode(&self, k: usize, params: &[f64]) -> Option<Action> {
        let c = self.choices.get(k)?;
        let o = self.param_offset(k);
        let v = |i: usize| params.get(o + i).copied().unwrap_or(0.0);
        Some(match c.name.as_str() {
            "DASH" => Action::Dash {
                power: v(0),
                direction: v(1),
            },
            "TURN" => Action::Turn { direction: v(0) },
            "KICK" => Action::Kick {
                power: v(0),
                direction: v(1),
            },
            "KICK_TO" => Action::KickTo {
                x: v(0),
                y: v(1),
                speed: v(2),
            },
            "MOVE_TO" => Action::MoveTo { x: v(0), y: v(1) },
            "DRIBBLE_TO" => Action::DribbleTo { x: v(0), y: v(1) },
            "INTERCEPT" => Action::Intercept,
            _ => return None,
        })
    }

    /// As [`ActionSpec::decode`] with parameters in [−1, 1] mapped linearly onto each range
    /// (inputs outside [−1, 1] are clamped first).
    pub fn decode_unit(&self, k: usize, unit: &[f64]) -> Option<Action> {
        let mut flat = vec![0.0; self.param_len()];
        let o = self.param_offset(k);
        for (i, ps) in self.choices.get(k)?.params.iter().enumerate() {
            let x = unit.get(o + i).copied().unwrap_or(0.0).clamp(-1.0, 1.0);
            flat[o + i] = ps.low + (x + 1.0) / 2.0 * (ps.high - ps.low);
        }
        self.decode(k, &flat)
    }
}

impl ActionSpec {
    /// gym-soccer's flat action vector `[a, dash_power, dash_dir, turn_dir, kick_power, kick_dir]`
    /// (hfo.md §7; MP-DQN's `pad_action` adds a seventh, unused tackle slot, which is ignored):
    /// `a` is rounded to the nearest of 0 (DASH), 1 (TURN), 2 (KICK). Values are taken as given and
    /// clamped by [`Action::validate`]; a non-finite `a` gives `None`.
    pub fn decode_gym_soccer(flat: &[f64]) -> Option<Action> {
        let a = *flat.first()?;
        if !a.is_finite() {
            return None;
        }
        let v = |i: usize| flat.get(i).copied().unwrap_or(0.0);
        Some(match a.round().clamp(0.0, 2.0) as u8 {
            0 => Action::Dash {
                power: v(1),
                direction: v(2),
            },
            1 => Action::Turn { direction: v(3) },
            _ => Action::Kick {
                power: v(4),
                direction: v(5),
            },
        })
    }
}

/// The thesis' action parameterisations ψ (seed 004 §3.3.2, eq. 3.5): a network output
/// `a = (t, x₁, …, xₙ)` in [−1, 1] becomes an HFO action. `t` picks the action type by splitting
/// [−1, 1] into equal bins in the order listed; powers map as `100·x` ([−100, 100]), directions as
/// `180·x`, mid-level targets pass through (HFO's normalised frame), speeds as `(x + 1)/2·3`.
/// (The thesis' Fig. 3.4 example maps 0.64 to 120.4°, which no linear map of [−1, 1] onto
/// [−180, 180] gives; we use the linear map its text defines.)
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Psi {
    /// Go-to-ball: DASH at a constant power; `a = (direction)`.
    DirectionalDash {
        /// The constant power C^power.
        power: f64,
    },
    /// Go-to-ball: DASH(power, direction); `a = (power, direction)`.
    CompleteDash,
    /// Ball-to-goal: D = {DASH, KICK, TURN}; `a = (t, power, direction)`.
    LowLevel,
    /// With opponent: D = {KICK_TO, DRIBBLE_TO, MOVE_TO}; `a = (t, x, y, speed)`.
    MidLevel,
    /// With opponent: D = {DRIBBLE_TO, MOVE_TO, SHOOT}; `a = (t, x, y, speed)` (speed unused).
    MidHigh,
}

impl Psi {
    /// The CLI names (`--action-space`), in the thesis' order.
    pub const NAMES: [&'static str; 5] = [
        "directional-dash",
        "complete-dash",
        "low",
        "mid",
        "mid-high",
    ];

    /// The constant dash power C^power of the directional dash (the thesis gives no value; 100,
    /// HFO's maximum, is ours).
    pub const DIRECTIONAL_DASH_POWER: f64 = 100.0;

    /// Parses a CLI name (see [`Psi::NAMES`]).
    pub fn parse(s: &str) -> Option<Psi> {
        Some(match s {
            "directional-dash" => Psi::DirectionalDash {
                power: Psi::DIRECTIONAL_DASH_POWER,
            },
            "complete-dash" => Psi::CompleteDash,
            "low" => Psi::LowLevel,
            "mid" => Psi::MidLevel,
            "mid-high" => Psi::MidHigh,
            _ => return None,
        })
    }

    /// The CLI name.
    pub fn name(&self) -> &'static str {
        match self {
            Psi::DirectionalDash { .. } => "directional-dash",
            Psi::CompleteDash => "complete-dash",
            Psi::LowLevel => "low",
            Psi::MidLevel => "mid",
            Psi::MidHigh => "mid-high",
        }
    }

    /// ψ(a) for a learner: [`Psi::map`], with a wrong length or a non-finite output mapped to
    /// NOOP (the documented fallback: the env never sees a NaN, the step is spent doing nothing).
    pub fn map_or_noop(&self, a: &[f64]) -> Action {
        self.map(a).unwrap_or(Action::NoOp)
    }

    /// The length of the network output this parameterisation reads.
    pub fn dim(&self) -> usize {
        match self {
            Psi::DirectionalDash { .. } => 1,
            Psi::CompleteDash => 2,
            Psi::LowLevel => 3,
            Psi::MidLevel | Psi::MidHigh => 4,
        }
    }

    /// ψ(a). Inputs are clamped to [−1, 1]; a wrong length or a non-finite value gives `None`.
    pub fn map(&self, a: &[f64]) -> Option<Action> {
        if a.len() != self.dim() || a.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let x = |i: usize| a[i].clamp(-1.0, 1.0);
        let pick = |m: usize| (((x(0) + 1.0) / 2.0 * m as f64) as usize).min(m - 1);
        let speed = |v: f64| (v + 1.0) / 2.0 * 3.0;
        Some(match *self {
            Psi::DirectionalDash { power } => Action::Dash {
                power,
                direction: 180.0 * x(0),
            },
            Psi::CompleteDash => Action::Dash {
                power: 100.0 * x(0),
                direction: 180.0 * x(1),
            },
            Psi::LowLevel => match pick(3) {
                0 => Action::Dash {
                    power: 100.0 * x(1),
                    direction: 180.0 * x(2),
                },
                1 => Action::Kick {
                    power: 100.0 * x(1),
                    direction: 180.0 * x(2),
                },
                _ => Action::Turn {
                    direction: 180.0 * x(2),
                },
            },
            Psi::MidLevel => match pick(3) {
                0 => Action::KickTo {
                    x: x(1),
                    y: x(2),
                    speed: speed(x(3)),
                },
                1 => Action::DribbleTo { x: x(1), y: x(2) },
                _ => Action::MoveTo { x: x(1), y: x(2) },
            },
            Psi::MidHigh => match pick(3) {
                0 => Action::DribbleTo { x: x(1), y: x(2) },
                1 => Action::MoveTo { x: x(1), y: x(2) },
                _ => Action::Shoot,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gym_soccer_scaling() {
        let s = ActionSpec::hfo_low_level();
        assert_eq!(s.param_len(), 5);
        assert_eq!(s.param_mask(2), vec![false, false, false, true, true]);
        assert_eq!(
            s.decode_unit(0, &[1.0, 0.0, 0.0, 0.0, 0.0]),
            Some(Action::Dash {
                power: 100.0,
                direction: 0.0
            })
        );
        assert_eq!(
            s.decode_unit(2, &[0.0, 0.0, 0.0, -1.0, 0.5]),
            Some(Action::Kick {
                power: 0.0,
                direction: 90.0
            })
        );
        assert_eq!(s.decode(5, &[]), None);
    }

    #[test]
    fn gym_soccer_flat_vector() {
        let flat = [2.0, 10.0, 20.0, 30.0, 40.0, 50.0, 0.0];
        assert_eq!(
            ActionSpec::decode_gym_soccer(&flat),
            Some(Action::Kick {
                power: 40.0,
                direction: 50.0
            })
        );
        assert_eq!(
            ActionSpec::decode_gym_soccer(&[0.4, 10.0, 20.0]),
            Some(Action::Dash {
                power: 10.0,
                direction: 20.0
            })
        );
        assert_eq!(ActionSpec::decode_gym_soccer(&[f64::NAN]), None);
    }

    #[test]
    fn thesis_psi_maps() {
        // Fig. 3.4's tuple: t = −0.03 → DASH among {DASH, KICK, TURN}, power 82.
        let a = Psi::LowLevel.map(&[-0.5, 0.82, 0.64]).unwrap();
        assert!(
            matches!(a, Action::Dash { power, direction } if (power - 82.0).abs() < 1e-9 && (direction - 115.2).abs() < 1e-9)
        );
        assert!(matches!(
            Psi::LowLevel.map(&[0.0, 0.5, 0.0]),
            Some(Action::Kick { .. })
        ));
        assert!(
            matches!(Psi::LowLevel.map(&[1.0, 0.5, 0.5]), Some(Action::Turn { direction }) if direction == 90.0)
        );
        assert_eq!(
            Psi::DirectionalDash { power: 100.0 }.map(&[-0.5]),
            Some(Action::Dash {
                power: 100.0,
                direction: -90.0
            })
        );
        assert_eq!(
            Psi::MidLevel.map(&[-1.0, 0.2, -0.3, 1.0]),
            Some(Action::KickTo {
                x: 0.2,
                y: -0.3,
                speed: 3.0
            })
        );
        assert_eq!(Psi::MidHigh.map(&[0.9, 0.0, 0.0, 0.0]), Some(Action::Shoot));
        assert_eq!(Psi::MidHigh.map(&[0.0, 0.0]), None);
        assert_eq!(Psi::CompleteDash.map(&[f64::INFINITY, 0.0]), None);
        assert_eq!(
            Psi::CompleteDash.map_or_noop(&[f64::NAN, 0.0]),
            Action::NoOp
        );
    }

    #[test]
    fn psi_bins_edges_clamps_and_names() {
        // t splits [−1, 1] into three equal bins; the edges −1/3 and 1/3 belong to the upper bin,
        // t = 1 to the last.
        let kind = |t: f64| match Psi::MidHigh.map(&[t, 0.0, 0.0, 0.0]).unwrap() {
            Action::DribbleTo { .. } => 0,
            Action::MoveTo { .. } => 1,
            Action::Shoot => 2,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            [-1.0, -0.34, -1.0 / 3.0 + 1e-12, 0.0, 0.34, 1.0, 5.0, -7.0].map(kind),
            [0, 0, 1, 1, 2, 2, 2, 0]
        );
        // Out-of-range parameters clamp to [−1, 1] before the linear maps.
        assert_eq!(
            Psi::CompleteDash.map(&[3.0, -2.0]),
            Some(Action::Dash {
                power: 100.0,
                direction: -180.0
            })
        );
        assert_eq!(
            Psi::MidLevel.map(&[-1.0, 0.5, 9.0, -1.0]),
            Some(Action::KickTo {
                x: 0.5,
                y: 1.0,
                speed: 0.0
            })
        );
        for name in Psi::NAMES {
            assert_eq!(Psi::parse(name).unwrap().name(), name);
        }
        assert_eq!(Psi::parse("high"), None);
    }
}
