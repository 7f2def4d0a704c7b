//! Pitch geometry: constants and pure functions, no rapier (`serverparam.cpp:112-123`, `object.cpp:297-338`).
//!
//! # How it works
//! 1. The pitch is 105 × 68 m centred on the origin; the HFO half is 0 ≤ x ≤ 52.5, |y| ≤ 34.
//! 2. The goals have no nets or walls: only four post circles of radius 0.06 at (±52.44, ±7.07).
//! 3. The goal test line is x = 52.5 + ball radius; a goal needs the crossing within |y| ≤ 7.07.

use crate::sim::state::Vec2;

/// Pitch length (x extent), m.
pub const PITCH_LENGTH: f64 = 105.0;
/// Pitch width (y extent), m.
pub const PITCH_WIDTH: f64 = 68.0;
/// Half of the pitch length, m.
pub const HALF_LENGTH: f64 = 52.5;
/// Half of the pitch width, m.
pub const HALF_WIDTH: f64 = 34.0;
/// Goal width between the posts' inner edges, m.
pub const GOAL_WIDTH: f64 = 14.02;
/// Half the goal width, m.
pub const GOAL_HALF_WIDTH: f64 = 7.01;
/// Goal depth (drawing only; there is no net in the physics), m.
pub const GOAL_DEPTH: f64 = 2.44;
/// Goal post radius (a hard-coded getter in rcssserver, `serverparam.h:951`), m.
pub const GOAL_POST_RADIUS: f64 = 0.06;
/// Penalty area length, m.
pub const PENALTY_AREA_LENGTH: f64 = 16.5;
/// Penalty area width, m.
pub const PENALTY_AREA_WIDTH: f64 = 40.32;
/// Goal area length, m.
pub const GOAL_AREA_LENGTH: f64 = 5.5;
/// Goal area width, m.
pub const GOAL_AREA_WIDTH: f64 = 18.32;
/// Centre circle radius, m.
pub const CENTER_CIRCLE_RADIUS: f64 = 9.15;
/// Penalty spot distance from the goal line, m.
pub const PENALTY_SPOT_DIST: f64 = 11.0;
/// Corner arc radius, m.
pub const CORNER_ARC_RADIUS: f64 = 1.0;

/// Centres of the four post circles.
pub const POSTS: [Vec2; 4] = [
    Vec2::new(
        HALF_LENGTH - GOAL_POST_RADIUS,
        -(GOAL_HALF_WIDTH + GOAL_POST_RADIUS),
    ),
    Vec2::new(
        HALF_LENGTH - GOAL_POST_RADIUS,
        GOAL_HALF_WIDTH + GOAL_POST_RADIUS,
    ),
    Vec2::new(
        -(HALF_LENGTH - GOAL_POST_RADIUS),
        -(GOAL_HALF_WIDTH + GOAL_POST_RADIUS),
    ),
    Vec2::new(
        -(HALF_LENGTH - GOAL_POST_RADIUS),
        GOAL_HALF_WIDTH + GOAL_POST_RADIUS,
    ),
];

/// The post rcssserver considers "nearest" to a point: chosen from the signs of x and y only.
#[inline]
pub fn nearest_post(p: Vec2) -> Vec2 {
    Vec2::new(
        if p.x > 0.0 { 1.0 } else { -1.0 } * (HALF_LENGTH - GOAL_POST_RADIUS),
        if p.y > 0.0 { 1.0 } else { -1.0 } * (GOAL_HALF_WIDTH + GOAL_POST_RADIUS),
    )
}

/// `HFORef::inHFOArea`: 0 ≤ x ≤ 52.5 and |y| ≤ 34, inclusive.
#[inline]
pub fn in_hfo_area(p: Vec2) -> bool {
    (0.0..=HALF_LENGTH).contains(&p.x) && p.y.abs() <= HALF_WIDTH
}

/// rcssserver's `crossGoalLine` for the right (+x) goal, with the ball radius `ball_size`.
///
/// True iff the ball moved in x, is now entirely past x = 52.5 + ball_size, was not past it before,
/// was not already beside the goal behind the line, and the segment prev→now meets the test line
/// within |y| ≤ 7.01 + 0.06.
pub fn crossed_right_goal_line(prev: Vec2, now: Vec2, ball_size: f64) -> bool {
    let line = HALF_LENGTH + ball_size;
    let half = GOAL_HALF_WIDTH + GOAL_POST_RADIUS;
    if prev.x == now.x || now.x <= line || prev.x.abs() > line {
        return false;
    }
    if prev.y.abs() > half && prev.x.abs() > HALF_LENGTH {
        return false;
    }
    let t = (line - prev.x) / (now.x - prev.x);
    let y = prev.y + t * (now.y - prev.y);
    y.abs() <= half
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn posts_sit_outside_the_goal_mouth() {
        // 7.01 + 0.06 is 7.069999999999999 in f64, as in the server's double arithmetic.
        let (px, py) = (
            HALF_LENGTH - GOAL_POST_RADIUS,
            GOAL_HALF_WIDTH + GOAL_POST_RADIUS,
        );
        assert!((px - 52.44).abs() < 1e-12 && (py - 7.07).abs() < 1e-12);
        assert_eq!(nearest_post(Vec2::new(50.0, 3.0)), Vec2::new(px, py));
        assert_eq!(nearest_post(Vec2::new(50.0, -3.0)), Vec2::new(px, -py));
        assert_eq!(nearest_post(Vec2::new(-50.0, -3.0)), Vec2::new(-px, -py));
    }

    #[test]
    fn goal_line_test_matches_the_server_edges() {
        // (from, to, crossed) of a ball of radius 0.085.
        let cases = [
            ((52.0, 0.0), (53.0, 0.0), true),
            ((52.0, 7.0), (53.0, 7.1), true),
            ((52.0, 7.5), (53.0, 7.5), false),
            // entirely past the line is required
            ((52.0, 0.0), (52.58, 0.0), false),
            // already past before
            ((52.6, 0.0), (53.0, 0.0), false),
        ];
        for ((x0, y0), (x1, y1), crossed) in cases {
            let (from, to) = (Vec2::new(x0, y0), Vec2::new(x1, y1));
            assert_eq!(
                crossed_right_goal_line(from, to, 0.085),
                crossed,
                "{from:?} → {to:?}"
            );
        }
        assert!(in_hfo_area(Vec2::new(0.0, 34.0)) && !in_hfo_area(Vec2::new(-0.01, 0.0)));
    }
}
