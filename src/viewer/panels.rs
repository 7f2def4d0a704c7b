//! What the viewer's panels show, computed as plain data (no egui), so it is unit-tested.
//!
//! # How it works
//! [`Panel`] is one frame's worth of text for the side panels: cycle and episode, status, the
//! score tally over finished episodes ([`ScoreTally`]), the controlled agent's observation with
//! feature names ([`feature_rows`]), its last action with parameters ([`ActionSummary`]) and the
//! reward terms ([`reward_rows`]). The sessions (`session.rs`) fill it; the window only lays it out.

use crate::hfo::features::FeatureInfo;
use crate::hfo::rewards::RewardTerms;
use crate::hfo::{Action, Status};

/// Episode outcomes so far.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ScoreTally {
    /// Finished episodes.
    pub episodes: u64,
    /// Episodes that met the task's success rule.
    pub successes: u64,
    /// Finished episodes by terminal status, in [`Status::ALL`] order (`InGame` unused).
    pub by_status: [u64; 6],
}

impl ScoreTally {
    /// Counts one finished episode.
    pub fn record(&mut self, status: Status, success: bool) {
        self.episodes += 1;
        self.successes += u64::from(success);
        if let Some(i) = Status::ALL.iter().position(|s| *s == status) {
            self.by_status[i] += 1;
        }
    }

    /// Successes / episodes (0 before the first episode ends).
    pub fn success_rate(&self) -> f64 {
        if self.episodes == 0 {
            0.0
        } else {
            self.successes as f64 / self.episodes as f64
        }
    }

    /// (HFO status name, count) of every status that occurred.
    pub fn status_counts(&self) -> Vec<(&'static str, u64)> {
        Status::ALL
            .iter()
            .zip(self.by_status)
            .filter(|(_, n)| *n > 0)
            .map(|(s, n)| (s.hfo_name(), n))
            .collect()
    }
}

/// One observation value with its feature's name.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureRow {
    /// Index in the vector.
    pub index: usize,
    /// Feature name (`feature<i>` past the end of the name table).
    pub name: String,
    /// Value.
    pub value: f32,
    /// The value is outside the feature's documented range (HFO's −2 invalid marker included).
    pub out_of_range: bool,
}

/// Pairs an observation with the feature table (`halffield tasks --features TASK`).
pub fn feature_rows(names: &[FeatureInfo], obs: &[f32]) -> Vec<FeatureRow> {
    obs.iter()
        .enumerate()
        .map(|(index, &value)| {
            let info = names.get(index);
            FeatureRow {
                index,
                name: info.map_or_else(|| format!("feature{index}"), |f| f.name.clone()),
                value,
                out_of_range: info.is_some_and(|f| !(value >= f.min && value <= f.max)),
            }
        })
        .collect()
}

/// An action's name and named parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionSummary {
    /// HFO's name (`DASH`, `KICK_TO`, …).
    pub name: &'static str,
    /// (parameter, value), only those the action has.
    pub params: Vec<(&'static str, f64)>,
}

impl ActionSummary {
    /// The summary of `action`.
    pub fn of(action: &Action) -> ActionSummary {
        ActionSummary {
            name: action.name(),
            params: action
                .params()
                .into_iter()
                .filter(|(n, _)| !n.is_empty())
                .collect(),
        }
    }

    /// "DASH(power=100.00, direction=-12.50)".
    pub fn text(&self) -> String {
        if self.params.is_empty() {
            return self.name.to_string();
        }
        let p: Vec<String> = self
            .params
            .iter()
            .map(|(n, v)| format!("{n}={v:.2}"))
            .collect();
        format!("{}({})", self.name, p.join(", "))
    }
}

/// The reward terms of one step as (name, value), total last.
pub fn reward_rows(t: &RewardTerms) -> Vec<(&'static str, f64)> {
    vec![
        ("move_to_ball", t.move_to_ball),
        ("kickable_bonus", t.kickable_bonus),
        ("kick_to_goal", t.kick_to_goal),
        ("end_of_trial", t.end_of_trial),
        ("total", t.total),
    ]
}

/// One frame of panel data.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    /// Server cycle of the state shown.
    pub cycle: u64,
    /// 0-based episode of the state shown.
    pub episode: u64,
    /// Agent steps into that episode.
    pub episode_step: u64,
    /// Status after the last step.
    pub status: Status,
    /// Outcomes of the finished episodes.
    pub tally: ScoreTally,
    /// Which agent the observation belongs to ("offense 11"), if any.
    pub agent: Option<String>,
    /// The agent's observation.
    pub features: Vec<FeatureRow>,
    /// Its last action.
    pub action: Option<ActionSummary>,
    /// Reward terms of its last step (a recording keeps only the total).
    pub rewards: Vec<(&'static str, f64)>,
}

/// Frame times of a viewer run, for the status line and `--stats`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Milliseconds between the starts of consecutive frames.
    intervals_ms: Vec<f64>,
    /// Milliseconds of work per frame: UI, simulation, scene, drawing, present.
    work_ms: Vec<f64>,
    /// Cycles advanced over the run.
    pub cycles: u64,
}

impl FrameStats {
    /// Records one frame.
    pub fn push(&mut self, interval_ms: Option<f64>, work_ms: f64, cycles: u32) {
        if let Some(i) = interval_ms {
            self.intervals_ms.push(i);
        }
        self.work_ms.push(work_ms);
        self.cycles += u64::from(cycles);
    }

    /// Frames recorded.
    pub fn frames(&self) -> usize {
        self.work_ms.len()
    }

    /// Mean frame interval (ms), over the frames after the first.
    pub fn mean_interval_ms(&self) -> f64 {
        mean(&self.intervals_ms)
    }

    /// Mean work per frame (ms).
    pub fn mean_work_ms(&self) -> f64 {
        mean(&self.work_ms)
    }

    /// The 95th percentile of the frame interval (ms).
    pub fn p95_interval_ms(&self) -> f64 {
        let mut v = self.intervals_ms.clone();
        v.sort_by(f64::total_cmp);
        v.get((v.len() * 95 / 100).min(v.len().saturating_sub(1)))
            .copied()
            .unwrap_or(0.0)
    }

    /// The last frame interval (ms), for the status line.
    pub fn last_interval_ms(&self) -> f64 {
        self.intervals_ms.last().copied().unwrap_or(0.0)
    }

    /// One line for the terminal.
    pub fn summary(&self) -> String {
        let secs = self.intervals_ms.iter().sum::<f64>() / 1000.0;
        format!(
            "{} frames: frame time mean {:.2} ms (p95 {:.2} ms, {:.0} frames/s), work per frame mean {:.2} ms, {} cycles ({:.0} cycles/s)",
            self.frames(),
            self.mean_interval_ms(),
            self.p95_interval_ms(),
            if self.mean_interval_ms() > 0.0 {
                1000.0 / self.mean_interval_ms()
            } else {
                0.0
            },
            self.mean_work_ms(),
            self.cycles,
            if secs > 0.0 {
                self.cycles as f64 / secs
            } else {
                0.0
            },
        )
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tally_counts_outcomes() {
        let mut t = ScoreTally::default();
        assert_eq!(t.success_rate(), 0.0);
        t.record(Status::Goal, true);
        t.record(Status::OutOfTime, false);
        t.record(Status::Goal, true);
        t.record(Status::CapturedByDefense, false);
        assert_eq!((t.episodes, t.successes), (4, 2));
        assert_eq!(t.success_rate(), 0.5);
        assert_eq!(
            t.status_counts(),
            vec![("GOAL", 2), ("CAPTURED_BY_DEFENSE", 1), ("OUT_OF_TIME", 1)]
        );
    }

    #[test]
    fn features_get_names_and_range_flags() {
        let names = vec![
            FeatureInfo {
                index: 0,
                name: "x_pos".into(),
                min: -1.0,
                max: 1.0,
            },
            FeatureInfo {
                index: 1,
                name: "able_to_kick".into(),
                min: -1.0,
                max: 1.0,
            },
        ];
        let rows = feature_rows(&names, &[0.5, -2.0, 3.0]);
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[0].name, "x_pos");
        assert!(!rows[0].out_of_range);
        assert!(rows[1].out_of_range);
        assert_eq!(rows[2].name, "feature2");
        assert!(!rows[2].out_of_range);
        assert!(feature_rows(&names, &[f32::NAN])[0].out_of_range);
    }

    #[test]
    fn actions_show_their_parameters() {
        let a = ActionSummary::of(&Action::Dash {
            power: 100.0,
            direction: -12.5,
        });
        assert_eq!(a.params, vec![("power", 100.0), ("direction", -12.5)]);
        assert_eq!(a.text(), "DASH(power=100.00, direction=-12.50)");
        assert_eq!(ActionSummary::of(&Action::Shoot).text(), "SHOOT");
    }

    #[test]
    fn reward_rows_end_with_the_total() {
        let t = RewardTerms {
            move_to_ball: 0.1,
            total: 0.1,
            ..RewardTerms::default()
        };
        let rows = reward_rows(&t);
        assert_eq!(rows.first(), Some(&("move_to_ball", 0.1)));
        assert_eq!(rows.last(), Some(&("total", 0.1)));
    }

    #[test]
    fn frame_stats_average() {
        let mut f = FrameStats::default();
        assert_eq!(f.mean_interval_ms(), 0.0);
        f.push(None, 2.0, 1);
        f.push(Some(10.0), 4.0, 2);
        f.push(Some(20.0), 3.0, 0);
        assert_eq!(f.frames(), 3);
        assert_eq!(f.mean_interval_ms(), 15.0);
        assert_eq!(f.mean_work_ms(), 3.0);
        assert_eq!(f.p95_interval_ms(), 20.0);
        assert_eq!(f.cycles, 3);
        assert!(
            f.summary()
                .starts_with("3 frames: frame time mean 15.00 ms")
        );
    }
}
