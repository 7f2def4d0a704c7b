//! Stage 4 of the server cycle: rcssserver's collision rule.
//!
//! # How it works
//! Up to 10 passes of mass-free separation of overlapping circles (each object moves to the average
//! of its proposals), then `v *= −0.1` for every object that collided. The overlap queries are
//! answered by the collision world of [`crate::sim::physics`].

use crate::sim::Vec2Ext;
use std::f64::consts::PI;

use crate::seed::Rng;
use crate::sim::state::Vec2;
use crate::sim::world::Match;

impl Match {
    /// rcssserver's `collisions()`: up to `max_passes` passes of mass-free, averaged separation,
    /// then `v *= -0.1` once for every object that collided in any pass.
    pub(super) fn collisions(&mut self) {
        let n = self.state.players.len();
        let s = &mut self.scratch;
        s.collided.iter_mut().for_each(|c| *c = false);
        let ball_r = self.config.ball.size;
        for _ in 0..self.config.collision.max_passes {
            s.centres[0] = self.state.ball.pos;
            for (c, p) in s.centres[1..].iter_mut().zip(&self.state.players) {
                *c = p.pos;
            }
            let pairs = self.world.overlapping_pairs(&s.centres);
            if pairs.is_empty() {
                break;
            }
            s.proposal_sum.iter_mut().for_each(|v| *v = Vec2::ZERO);
            s.proposal_count.iter_mut().for_each(|c| *c = 0);
            for &(i, j) in pairs {
                let ri = if i == 0 {
                    ball_r
                } else {
                    self.config.player_types[self.state.players[i - 1].player_type].player_size
                };
                let rj =
                    self.config.player_types[self.state.players[j - 1].player_type].player_size;
                let (pi, pj) =
                    separate(s.centres[i], ri, s.centres[j], rj, &mut self.rng.collision);
                s.proposal_sum[i] += pi;
                s.proposal_count[i] += 1;
                s.proposal_sum[j] += pj;
                s.proposal_count[j] += 1;
                s.collided[i] = true;
                s.collided[j] = true;
                if i == 0 {
                    self.state.players[j - 1].flags.ball_collision = true;
                } else {
                    self.state.players[i - 1].flags.player_collision = true;
                    self.state.players[j - 1].flags.player_collision = true;
                }
            }
            for k in 0..=n {
                if s.proposal_count[k] > 0 {
                    let p = s.proposal_sum[k] * (1.0 / s.proposal_count[k] as f64);
                    if k == 0 {
                        self.state.ball.pos = p;
                    } else {
                        self.state.players[k - 1].pos = p;
                    }
                }
            }
        }
        if s.collided[0] {
            self.state.ball.vel *= -0.1;
        }
        for k in 1..=n {
            if s.collided[k] {
                let p = &mut self.state.players[k - 1];
                p.vel *= -0.1;
            }
        }
    }
}

/// rcssserver's `calcCollisionPos`: both objects move equally (mass ignored) to just touching,
/// along the line through their midpoint.
fn separate(a: Vec2, ra: f64, b: Vec2, rb: f64, rng: &mut Rng) -> (Vec2, Vec2) {
    let m = (a + b) * 0.5;
    let mut u = a - m;
    let un = u.length();
    if a == b || (un < 1e-10 && (b - m).length() < 1e-10) {
        u = Vec2::polar(1.0, rng.uniform(-PI, PI));
    } else {
        u *= 1.0 / un;
    }
    let mut d = (ra + rb) * 0.5 + 1e-10;
    let mut na = m + u * d;
    let mut nb = m - u * d;
    let mut k = 0;
    while na.distance(nb) < ra + rb && k < 10 {
        d *= 1.0001;
        na = m + u * d;
        nb = m - u * d;
        k += 1;
    }
    (na, nb)
}
