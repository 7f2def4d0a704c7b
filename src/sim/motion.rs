//! Stage 3 of the server cycle: movement (rcssserver's `MPObject::_inc`) of the ball, then of each
//! player, with movement noise, wind and the goal posts.
//!
//! # How it works
//! Cap the acceleration, add it, cap the speed (only when pushed), commit the pending body angle,
//! add movement noise and wind, move `p += v` while handling the posts (push out, swept reflection),
//! decay `v`.

use crate::sim::Vec2Ext;
use std::f64::consts::PI;

use crate::seed::Rng;
use crate::sim::config::SimConfig;
use crate::sim::field::{GOAL_POST_RADIUS, nearest_post};
use crate::sim::physics::sweep_posts;
use crate::sim::state::Vec2;
use crate::sim::world::Match;

impl Match {
    pub(super) fn move_ball(&mut self) {
        let cfg = &self.config;
        let b = &mut self.state.ball;
        let a = self.scratch.ball_accel;
        let mut v = accelerate(b.vel, a, cfg.ball.accel_max, cfg.ball.speed_max);
        let r = cfg.ball_rand();
        if r > 0.0 {
            v += noise(&mut self.rng.ball_noise, v, r);
        }
        v += wind(cfg, v, cfg.ball.weight, &mut self.rng.ball_noise);
        let mut pos = b.pos;
        move_with_posts(&mut pos, &mut v, cfg.ball.size, &mut self.rng.collision);
        b.pos = pos;
        b.vel = v * cfg.ball.decay;
    }

    pub(super) fn move_player(&mut self, i: usize) {
        let cfg = &self.config;
        let p = &mut self.state.players[i];
        let ty = &cfg.player_types[p.player_type];
        let a = self.scratch.player_accel[i];
        let mut v = accelerate(p.vel, a, cfg.player.player_accel_max, ty.player_speed_max);
        if let Some(b) = self.scratch.pending_body[i] {
            p.body = b;
        }
        let r = cfg.player_rand();
        if r > 0.0 {
            v += noise(&mut self.rng.player_noise, v, r);
        }
        v += wind(cfg, v, cfg.player.player_weight, &mut self.rng.player_noise);
        let mut pos = p.pos;
        if move_with_posts(&mut pos, &mut v, ty.player_size, &mut self.rng.collision) {
            p.flags.post_collision = true;
        }
        p.pos = pos;
        p.vel = v * ty.player_decay;
    }
}

/// The velocity `v` after this cycle's acceleration `a`: `a` capped to `accel_max`, added, and
/// the sum capped to `speed_max`; unchanged when `a` is zero (the speed is capped only when
/// pushed, as in `MPObject::_inc`).
#[inline]
fn accelerate(mut v: Vec2, mut a: Vec2, accel_max: f64, speed_max: f64) -> Vec2 {
    if a.x != 0.0 || a.y != 0.0 {
        let an = a.length();
        if an > accel_max {
            a *= accel_max / an;
        }
        v += a;
        let vn = v.length();
        if vn > speed_max {
            v *= speed_max / vn;
        }
    }
    v
}

/// Movement noise: `polar(U[0, rand·|v|], U[−π, π])` (`object.cpp:447-454`).
#[inline]
fn noise(rng: &mut Rng, v: Vec2, rand: f64) -> Vec2 {
    let rho = rng.uniform(0.0, rand * v.length());
    let phi = rng.uniform(-PI, PI);
    Vec2::polar(rho, phi)
}

/// Wind (`object.cpp:457-473`): only when the effective wind_rand ≥ 1e−10; off in HFO.
#[inline]
fn wind(cfg: &SimConfig, v: Vec2, weight: f64, rng: &mut Rng) -> Vec2 {
    let wr = cfg.wind_rand();
    if wr < 1e-10 {
        return Vec2::ZERO;
    }
    let w = Vec2::polar(cfg.wind.wind_force, cfg.wind.wind_dir * PI / 180.0);
    let speed = v.length();
    let k = weight * cfg.wind.wind_weight;
    Vec2::new(
        speed * (w.x + rng.uniform(-wr, wr)) / k,
        speed * (w.y + rng.uniform(-wr, wr)) / k,
    )
}

/// Goal-post handling and the move `p += v` (`object.cpp:502-620`). Returns whether a post was hit.
fn move_with_posts(pos: &mut Vec2, vel: &mut Vec2, radius: f64, rng: &mut Rng) -> bool {
    let r = GOAL_POST_RADIUS + radius;
    let mut hit = false;
    // 1. Already overlapping a post (pushed there by a collision): project out radially, reflect v.
    for _ in 0..4 {
        let c = nearest_post(*pos);
        let off = *pos - c;
        if off.length_squared() >= r * r {
            break;
        }
        let dir = if off.length_squared() == 0.0 {
            Vec2::polar(1.0, rng.uniform(-PI, PI))
        } else {
            off * (1.0 / off.length())
        };
        let mut scale = r;
        let mut np = c + dir * scale;
        while (np - c).length_squared() < r * r {
            scale *= 1.01;
            np = c + dir * scale;
        }
        *pos = np;
        if vel.x != 0.0 || vel.y != 0.0 {
            let vn = vel.dot(dir);
            *vel -= dir * (2.0 * vn);
        }
        hit = true;
    }
    // 2. Swept test along the move, reflecting the remaining displacement at each hit.
    let mut q = *pos + *vel;
    for _ in 0..8 {
        if *pos == q {
            break;
        }
        let Some((t, c)) = sweep_posts(*pos, q, radius) else {
            break;
        };
        let h = *pos + (q - *pos) * t;
        let nrm = {
            let d = h - c;
            let dn = d.length();
            if dn > 0.0 {
                d * (1.0 / dn)
            } else {
                Vec2::new(1.0, 0.0)
            }
        };
        *pos = h + nrm * 1e-10;
        let rest = q - *pos;
        let reflected = rest - nrm * (2.0 * rest.dot(nrm));
        q = *pos + reflected;
        let speed = vel.length();
        let rn = reflected.length();
        if rn > 0.0 {
            *vel = reflected * (speed / rn);
        }
        hit = true;
    }
    *pos = q;
    hit
}
