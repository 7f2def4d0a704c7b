//! The observer's view of the state: the own frame (the right team's mirrored), the players in
//! HFO's order.

use std::f64::consts::PI;

use super::*;
use crate::sim::config::SimConfig;
use crate::sim::state::{MatchState, Side, Vec2, normalize_angle};

/// A player as the observer sees it, in the observer's own frame.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Seen {
    pub(super) pos: Vec2,
    pub(super) vel: Vec2,
    pub(super) body: f64,
    pub(super) unum: u8,
    /// Squared distance from the observer (sort key).
    pub(super) d2: f64,
}

/// Everything the feature functions read, in the observer's own frame.
pub(super) struct View {
    pub(super) offense: bool,
    pub(super) me: Seen,
    pub(super) stamina: f64,
    pub(super) frozen: bool,
    pub(super) collides_ball: bool,
    pub(super) collides_player: bool,
    pub(super) collides_post: bool,
    pub(super) kickable: bool,
    pub(super) ball_pos: Vec2,
    pub(super) ball_vel: Vec2,
    /// Teammates, nearest first.
    pub(super) mates: [Seen; MAX_PLAYERS],
    pub(super) n_mates: usize,
    /// Opponents, nearest first.
    pub(super) opps: [Seen; MAX_PLAYERS],
    pub(super) n_opps: usize,
    /// Half the default kickable width: an opponent's angular half-width is atan2(this, d).
    pub(super) opp_half_width: f64,
}

impl View {
    pub(super) fn new(state: &MatchState, cfg: &SimConfig, me: usize) -> View {
        let p = &state.players[me];
        let flip = p.id.side == Side::Right;
        let pos = |v: Vec2| if flip { -v } else { v };
        let ang = |a: f64| {
            if flip { normalize_angle(a + PI) } else { a }
        };
        let me_pos = pos(p.pos);
        let mut view = View {
            offense: !flip,
            me: Seen {
                pos: me_pos,
                vel: pos(p.vel),
                body: ang(p.body),
                unum: p.id.unum,
                d2: 0.0,
            },
            stamina: p.stamina,
            frozen: p.tackle_cycles > 0,
            collides_ball: p.flags.ball_collision,
            collides_player: p.flags.player_collision,
            collides_post: p.flags.post_collision,
            kickable: kickable(p, &state.ball, cfg),
            ball_pos: pos(state.ball.pos),
            ball_vel: pos(state.ball.vel),
            mates: [Seen::default(); MAX_PLAYERS],
            n_mates: 0,
            opps: [Seen::default(); MAX_PLAYERS],
            n_opps: 0,
            opp_half_width: 0.5 * cfg.kickable_area(&cfg.player_types[0]),
        };
        for (i, q) in state.players.iter().enumerate() {
            if i == me {
                continue;
            }
            let qp = pos(q.pos);
            let seen = Seen {
                pos: qp,
                vel: pos(q.vel),
                body: ang(q.body),
                unum: q.id.unum,
                d2: qp.distance_squared(me_pos),
            };
            let (list, n) = if q.id.side == p.id.side {
                (&mut view.mates, &mut view.n_mates)
            } else {
                (&mut view.opps, &mut view.n_opps)
            };
            // More than 22 players cannot come from a valid roster; extra ones are ignored.
            if *n < MAX_PLAYERS {
                list[*n] = seen;
                *n += 1;
            }
        }
        sort_nearest(&mut view.mates[..view.n_mates]);
        sort_nearest(&mut view.opps[..view.n_opps]);
        view
    }

    pub(super) fn mates(&self) -> &[Seen] {
        &self.mates[..self.n_mates]
    }

    pub(super) fn opps(&self) -> &[Seen] {
        &self.opps[..self.n_opps]
    }
}

/// Stable insertion sort by distance (≤ 21 elements, no allocation).
pub(super) fn sort_nearest(list: &mut [Seen]) {
    for i in 1..list.len() {
        let mut j = i;
        while j > 0 && list[j - 1].d2 > list[j].d2 {
            list.swap(j - 1, j);
            j -= 1;
        }
    }
}
