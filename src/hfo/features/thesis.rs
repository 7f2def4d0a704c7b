//! The thesis' observation sets (seed 004 §3.3.1): S^gtb, S^btg and S^bgopp.
//!
//! # How it works
//! The values are positions in **metres**, un-normalised, in the observer's own frame (the
//! offense sees the server's frame; a defense observer the frame rotated by 180°, as every HFO
//! feature), read from the exact state (`--fullstate`):
//!
//! | set | values | thesis |
//! |---|---|---|
//! | [`FeatureSet::Gtb`] | `x_robot − x_ball, y_robot − y_ball` | S^gtb = {x^rel, y^rel}, the ball at the origin |
//! | [`FeatureSet::Btg`] | `x_robot, y_robot, x_ball, y_ball, k` | S^btg, k = 1 kickable / 0 not |
//! | [`FeatureSet::Bgopp`] | S^btg, then `x_opp, y_opp` | S^bgopp |
//!
//! The thesis gives the ranges x ∈ [−52, 52], y ∈ [−34, 34] and no scaling, so none is applied
//! here (a learner scales its inputs itself). The kickable flag is HFO's (librcsc's buffered
//! radius, [`super::kickable`]) as 0/1, not HFO's ±1. The opponent of S^bgopp is the nearest
//! player of the other team (in the thesis' penalty task there is only the goalie); with no
//! opponent in the state both values are 0 (documented choice: the thesis has no such case).

use super::FeatureSet;
use super::view::View;

/// Number of values of a thesis set (independent of the team sizes); `None` for HFO's sets.
pub fn thesis_count(set: FeatureSet) -> Option<usize> {
    match set {
        FeatureSet::Gtb => Some(2),
        FeatureSet::Btg => Some(5),
        FeatureSet::Bgopp => Some(7),
        FeatureSet::Low | FeatureSet::High => None,
    }
}

/// The bound of every thesis value's magnitude, m: a position stays within the pitch plus the
/// run-off (|x| ≤ 52.5 + 5, |y| ≤ 34 + 5), a difference of two within twice that.
pub const THESIS_BOUND: f32 = 2.0 * 57.5;

/// Fills `out` with the thesis set `set` of the view (see the module doc). HFO's sets are not
/// handled here (they leave `out` empty).
pub(super) fn fill_thesis(view: &View, set: FeatureSet, out: &mut Vec<f32>) {
    out.clear();
    let me = view.me.pos;
    let ball = view.ball_pos;
    let k = if view.kickable { 1.0 } else { 0.0 };
    match set {
        FeatureSet::Gtb => {
            out.extend([(me.x - ball.x) as f32, (me.y - ball.y) as f32]);
        }
        FeatureSet::Btg | FeatureSet::Bgopp => {
            out.extend([
                me.x as f32,
                me.y as f32,
                ball.x as f32,
                ball.y as f32,
                k as f32,
            ]);
            if set == FeatureSet::Bgopp {
                let opp = view.opps().first().map(|o| o.pos);
                let (x, y) = opp.map_or((0.0, 0.0), |p| (p.x, p.y));
                out.extend([x as f32, y as f32]);
            }
        }
        FeatureSet::Low | FeatureSet::High => {}
    }
}

/// The names of a thesis set's values, in order.
pub(super) fn thesis_names(set: FeatureSet) -> &'static [&'static str] {
    match set {
        FeatureSet::Gtb => &["rel_x", "rel_y"],
        FeatureSet::Btg => &["self_x", "self_y", "ball_x", "ball_y", "self_kickable"],
        FeatureSet::Bgopp => &[
            "self_x",
            "self_y",
            "ball_x",
            "ball_y",
            "self_kickable",
            "opponent_x",
            "opponent_y",
        ],
        FeatureSet::Low | FeatureSet::High => &[],
    }
}

#[cfg(test)]
mod tests {
    use crate::hfo::features::tests::{features as obs, player_at, world};
    use crate::hfo::features::{FeatureSet, feature_count, feature_names};
    use crate::sim::state::{MatchState, Side, Vec2};

    fn state(ball: Vec2, players: &[(Side, u8, f64, f64)]) -> MatchState {
        let players = players
            .iter()
            .map(|&(side, unum, x, y)| player_at(side, unum, x, y))
            .collect();
        world(players, ball)
    }

    #[test]
    fn thesis_sets_in_metres_closed_form() {
        let s = state(
            Vec2::new(12.0, -3.0),
            &[(Side::Left, 11, 10.0, 5.0), (Side::Right, 1, 50.0, 0.5)],
        );
        assert_eq!(obs(FeatureSet::Gtb, &s, 0), vec![-2.0, 8.0]);
        assert_eq!(
            obs(FeatureSet::Btg, &s, 0),
            vec![10.0, 5.0, 12.0, -3.0, 0.0]
        );
        assert_eq!(
            obs(FeatureSet::Bgopp, &s, 0),
            vec![10.0, 5.0, 12.0, -3.0, 0.0, 50.0, 0.5]
        );
        // The defense observer sees its own frame (rotated by 180°).
        assert_eq!(
            obs(FeatureSet::Bgopp, &s, 1),
            vec![-50.0, -0.5, -12.0, 3.0, 0.0, -10.0, -5.0]
        );
        // Kickable: the ball 0.5 m away (inside librcsc's 1.03 m).
        let k = state(Vec2::new(10.5, 5.0), &[(Side::Left, 11, 10.0, 5.0)]);
        assert_eq!(obs(FeatureSet::Btg, &k, 0)[4], 1.0);
        // No opponent: its two values are 0.
        assert_eq!(&obs(FeatureSet::Bgopp, &k, 0)[5..], &[0.0, 0.0]);
        for (set, n) in [
            (FeatureSet::Gtb, 2),
            (FeatureSet::Btg, 5),
            (FeatureSet::Bgopp, 7),
        ] {
            assert_eq!(feature_count(set, 3, 4), n);
            assert_eq!(feature_names(set, 3, 4).len(), n);
        }
        for name in FeatureSet::NAMES {
            let set = FeatureSet::parse(name).unwrap();
            let text = serde_json::to_string(&set).unwrap();
            assert_eq!(text, format!("\"{name}\""));
        }
    }
}
