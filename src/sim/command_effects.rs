//! Stage 1 of the server cycle: the effects of the body commands (rcssserver's `Player::dash`,
//! `turn`, `kick`, `tackle`, `goalieCatch`).
//!
//! # How it works
//! Each accepted command changes the state at once, in the shuffled receive order: a dash debits
//! stamina and adds to the player's acceleration, a turn computes the pending body angle, a kick
//! tests kickability on the current positions and adds the ball's acceleration, a tackle freezes
//! the tackler and rolls its success, a catch moves the goalie beside the ball. Refused commands
//! are recorded with their reason.

use crate::sim::Vec2Ext;
use std::f64::consts::PI;

use crate::sim::Event;
use crate::sim::command::Command;
use crate::sim::config::PlayerType;
use crate::sim::state::{Vec2, normalize_angle};
use crate::sim::world::Match;

impl Match {
    /// Stage 1 for one player: rcssserver's immediate effects on command receipt.
    pub(super) fn apply_command(&mut self, i: usize, cmd: Command) {
        if cmd == Command::NoOp {
            return;
        }
        if !cmd.is_finite() {
            self.reject(i, "non-finite parameter");
            return;
        }
        if self.state.players[i].tackle_cycles > 0 {
            self.reject(i, "frozen by a tackle");
            return;
        }
        let cfg = &self.config;
        let ty: &PlayerType = &cfg.player_types[self.state.players[i].player_type];
        let deg = PI / 180.0;
        match cmd {
            Command::NoOp => {}
            Command::Dash { power, dir } => {
                let d = &cfg.dash;
                let power = power.clamp(d.min_dash_power, d.max_dash_power);
                let mut dir = dir.clamp(d.min_dash_angle, d.max_dash_angle);
                if d.dash_angle_step >= 1e-10 {
                    dir = d.dash_angle_step * (dir / d.dash_angle_step).round_ties_even();
                }
                let p = &mut self.state.players[i];
                let back = power < 0.0;
                let mut need = if back { -2.0 * power } else { power };
                need = need.min(p.stamina + ty.extra_stamina);
                p.stamina = (p.stamina - need).max(0.0);
                let power = if back { -need / 2.0 } else { need };
                let a = dir.abs();
                let dir_rate = if a > 90.0 {
                    d.back_dash_rate
                        - (d.back_dash_rate - d.side_dash_rate) * (1.0 - (a - 90.0) / 90.0)
                } else {
                    d.side_dash_rate + (1.0 - d.side_dash_rate) * (1.0 - a / 90.0)
                }
                .clamp(0.0, 1.0);
                let edp = (p.effort * power * dir_rate * ty.dash_power_rate).abs();
                let heading = p.body + dir * deg + if back { PI } else { 0.0 };
                self.scratch.player_accel[i] += Vec2::polar(edp, heading);
            }
            Command::Turn { moment } => {
                let m = moment.clamp(cfg.dash.min_moment, cfg.dash.max_moment) * deg;
                let r = cfg.player_rand();
                let factor = if r > 0.0 {
                    1.0 + self.rng.turn_noise.uniform(-r, r)
                } else {
                    1.0
                };
                let p = &self.state.players[i];
                let turned = factor * m / (1.0 + ty.inertia_moment * p.vel.length());
                self.scratch.pending_body[i] = Some(normalize_angle(p.body + turned));
            }
            Command::Kick { power, dir } => {
                if !self.state.play_mode.is_live() {
                    self.reject(i, "kick outside a live play mode");
                    return;
                }
                let p = &self.state.players[i];
                let rel = self.state.ball.pos - p.pos;
                let ka = cfg.kickable_area(ty);
                if rel.length_squared() > ka * ka {
                    self.reject(i, "ball not kickable");
                    return;
                }
                let power = power.clamp(cfg.kick.min_power, cfg.kick.max_power);
                let dir = dir.clamp(cfg.dash.min_moment, cfg.dash.max_moment) * deg;
                let dir_diff = normalize_angle(rel.angle() - p.body).abs();
                let dist_ball = rel.length() - ty.player_size - cfg.ball.size;
                let eff = power
                    * ty.kick_power_rate
                    * (1.0 - 0.25 * dir_diff / PI - 0.25 * dist_ball / ty.kickable_margin);
                let mut a = Vec2::polar(eff, p.body + dir);
                let kr = cfg.kick_rand(ty);
                if kr > 0.0 {
                    let pos_rate = 0.5 + 0.25 * (dir_diff / PI + dist_ball / ty.kickable_margin); // [0.5, 1.0]
                    let speed_rate = 0.5
                        + 0.5 * self.state.ball.vel.length()
                            / (cfg.ball.speed_max * cfg.ball.decay);
                    let max_rand = kr * (power / cfg.kick.max_power) * (pos_rate + speed_rate);
                    let rho = self.rng.kick_noise.uniform(0.0, max_rand.abs());
                    let phi = self.rng.kick_noise.uniform(-PI, PI);
                    a += Vec2::polar(rho, phi);
                }
                self.scratch.ball_accel += a;
                self.state.players[i].flags.kicked = true;
                let id = self.state.players[i].id;
                self.scratch.events.push(Event::Kicked { player: id });
            }
            Command::Tackle { dir } => {
                let t = &cfg.tackle;
                let p = &mut self.state.players[i];
                p.tackle_cycles = t.tackle_cycles;
                p.flags.tackled = true;
                let id = p.id;
                let body = p.body;
                let r = (self.state.ball.pos - p.pos).rotate(Vec2::from_angle(-body));
                let td = if r.x > 0.0 {
                    t.tackle_dist
                } else {
                    t.tackle_back_dist
                };
                let mut success = false;
                if td.abs() > 1e-5 {
                    let fail = (r.x.abs() / td).powf(t.tackle_exponent)
                        + (r.y.abs() / t.tackle_width).powf(t.tackle_exponent);
                    if fail < 1.0
                        && self.rng.tackle_roll.bernoulli(1.0 - fail)
                        && self.state.play_mode.is_live()
                    {
                        success = true;
                        let alpha = dir.clamp(cfg.dash.min_moment, cfg.dash.max_moment) * deg;
                        let mut eff = (t.max_back_tackle_power
                            + (t.max_tackle_power - t.max_back_tackle_power)
                                * (1.0 - alpha.abs() / PI))
                            * t.tackle_power_rate;
                        eff *= 1.0 - 0.5 * r.y.atan2(r.x).abs() / PI;
                        let mut a = Vec2::polar(eff, body + alpha);
                        let kr = cfg.kick_rand(ty);
                        if kr > 0.0 {
                            let pos_rate = 0.5 + 0.5 * (1.0 - fail);
                            let speed_rate = 0.5
                                + 0.5 * self.state.ball.vel.length()
                                    / (cfg.ball.speed_max * cfg.ball.decay);
                            let max_rand = kr * t.tackle_rand_factor * (pos_rate + speed_rate);
                            let rho = self.rng.tackle_noise.uniform(0.0, max_rand);
                            let phi = self.rng.tackle_noise.uniform(-PI, PI);
                            a += Vec2::polar(rho, phi);
                        }
                        self.scratch.ball_accel += a;
                    }
                }
                self.scratch.events.push(Event::Tackled {
                    player: id,
                    success,
                });
            }
            Command::Catch { dir } => {
                let c = &cfg.catch;
                let p = &self.state.players[i];
                if !p.goalie {
                    self.reject(i, "catch by a field player");
                    return;
                }
                if p.catch_ban > 0 || !self.state.play_mode.is_live() {
                    self.reject(i, "catch banned");
                    return;
                }
                let id = p.id;
                self.state.players[i].catch_ban = c.catch_ban_cycle;
                let p = &self.state.players[i];
                // δ = l·(stretch − 1): certain inside l − δ, linearly less likely out to l + δ.
                let delta = c.catchable_area_l * (ty.catchable_area_l_stretch - 1.0);
                let (l_min, l_max) = (c.catchable_area_l - delta, c.catchable_area_l + delta);
                let dir = p.body + dir.clamp(cfg.dash.min_moment, cfg.dash.max_moment) * deg;
                let q = (self.state.ball.pos - p.pos).rotate(Vec2::from_angle(-dir));
                let half_w = c.catchable_area_w * 0.5;
                let inside = q.x >= 0.0 && q.x <= l_max && q.y.abs() <= half_w;
                let success = inside && {
                    let prob = if q.x <= l_min {
                        c.catch_probability
                    } else {
                        (c.catch_probability
                            - c.catch_probability * (q.x - l_min) / (l_max - l_min))
                            .clamp(0.0, 1.0)
                    };
                    prob >= 1.0 || self.rng.tackle_roll.bernoulli(prob)
                };
                if success {
                    let ball = self.state.ball.pos;
                    let p = &mut self.state.players[i];
                    let rel = ball - p.pos;
                    let d = rel.length();
                    let contact = cfg.ball.size + ty.player_size;
                    if d > 0.0 {
                        p.pos = ball - rel * (contact / d);
                    }
                    self.scratch.pending_body[i] = Some(rel.angle());
                    p.vel = Vec2::ZERO;
                    p.flags.caught = true;
                    self.collisions();
                }
                self.scratch.events.push(Event::Caught {
                    player: id,
                    success,
                });
            }
            Command::Move { .. } => {
                // Only legal before kick-off / after a goal in standard play; never in HFO play_on.
                if self.state.play_mode.is_live() {
                    self.reject(i, "move during play_on");
                }
            }
        }
    }
}
