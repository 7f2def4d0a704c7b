//! `Body_GoToPoint2010`: turn toward a target, then dash, with librcsc's dash shaping.

use super::*;
use crate::sim::Vec2Ext;

/// `Body_GoToPoint2010` with all its parameters (`hfo.md` §5.5, `npc.md` §2.10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GoToPoint {
    /// Where to go (global frame).
    pub target: Vec2,
    /// "Already there" when the inertia point is closer than this, m.
    pub dist_thr: f64,
    /// Largest dash power.
    pub max_power: f64,
    /// Horizon of the inertia point and of the dash planning, cycles (librcsc: 100).
    pub cycles: u32,
    /// Smallest turn threshold, degrees (librcsc: 15).
    pub dir_thr: f64,
    /// Keep stamina above the recovery threshold (librcsc: true).
    pub save_recovery: bool,
    /// Allow the back-dash mode for near targets behind (librcsc: true).
    pub back_dash: bool,
    /// Omni-dash adjustment range beyond `dist_thr`, m (librcsc: 1.0).
    pub omni_dash_dist: f64,
}

impl GoToPoint {
    /// librcsc's defaults: 100 cycles, 15°, save recovery, back dash, 1 m omni-dash range.
    pub fn new(target: Vec2, dist_thr: f64, max_power: f64) -> GoToPoint {
        GoToPoint {
            target,
            dist_thr,
            max_power,
            cycles: 100,
            dir_thr: 15.0,
            save_recovery: true,
            back_dash: true,
            omni_dash_dist: 1.0,
        }
    }

    /// The command for this cycle, or `None` when librcsc would send its dummy `turn 0` and report
    /// failure: `max_power` below 0.1, already there (inertia point within `dist_thr`), or no
    /// dash needed (required acceleration below 0.05).
    ///
    /// Order as in librcsc: goal-post avoidance (own goal's posts, collision distance
    /// player_size + post radius + 0.2), omni-dash adjustment (side dashes at ±45°/±90° that bring
    /// the inertia point within `dist_thr` in ≤ 3 dashes), turn (threshold
    /// max(dir_thr, asin(dist_thr/dist)); back mode for targets < 2 m away, more than one maximal
    /// turn and more than 90° off, with stamina above the recovery threshold + 500), dash (the
    /// first speed that covers the along-body distance over `cycles` with the player decay,
    /// capped at the speed maximum; power capped by `max_power`, sign flipped in back mode, then
    /// the stamina-keeping limit).
    pub fn command(&self, b: Body<'_>) -> Option<Command> {
        let Body { state, cfg, me } = b;
        if !self.target.is_finite() || self.max_power.abs() < 0.1 {
            return None;
        }
        let p = &state.players[me];
        let ty = ptype(cfg, p);
        let cycles = self.cycles.max(1);
        let inertia = inertia_point(p.pos, p.vel, ty.player_decay, cycles);
        if (self.target - inertia).length() < self.dist_thr {
            return None;
        }
        let target = avoid_own_goal_posts(p, ty, cfg, self.target);
        if let Some(c) = self.omni_dash(b, target, inertia, cycles) {
            return Some(c);
        }
        // Turn (and the back-mode decision that the dash below also uses).
        let rel = target - inertia;
        let dist = rel.length();
        let speed = p.vel.length();
        let max_turn = max_turn_deg(cfg, ty, speed);
        let mut turn = normalize_angle(rel.angle() - p.body) / DEG;
        let mut back = false;
        if self.back_dash
            && turn.abs() > max_turn
            && turn.abs() > 90.0
            && dist < 2.0
            && p.stamina > recover_thr_value(cfg) + 500.0
        {
            // −100 power is as effective as +100 (the server applies dir rate 1 to a negative
            // power), so librcsc's 0.75 effectiveness test always passes with the defaults.
            let fwd = cfg.dash.max_dash_power * p.effort * ty.dash_power_rate;
            let bwd = cfg.dash.min_dash_power * p.effort * ty.dash_power_rate;
            if bwd.abs() > fwd.abs() * 0.75 {
                back = true;
                turn = normalize_angle((turn + 180.0) * DEG) / DEG;
            }
        }
        let mut thr = 180.0;
        if self.dist_thr < dist {
            thr = (self.dist_thr / dist).asin() / DEG;
        }
        let thr = thr.max(self.dir_thr);
        if turn.abs() >= thr {
            return Some(turn_command(p, ty, turn));
        }
        // Dash.
        let accel_angle = p.body + if back { PI } else { 0.0 };
        let rel_a = rel.rotate(Vec2::from_angle(-accel_angle));
        let first_speed = first_term_geom(rel_a.x, ty.player_decay, cycles)
            .clamp(-ty.player_speed_max, ty.player_speed_max);
        let vel_a = p.vel.rotate(Vec2::from_angle(-accel_angle));
        let required = first_speed - vel_a.x;
        if required.abs() < 0.05 {
            return None;
        }
        let dash_rate = p.effort * ty.dash_power_rate;
        let mut power = (required / dash_rate).min(self.max_power);
        if back {
            power = -power;
        }
        power = power.clamp(cfg.dash.min_dash_power, cfg.dash.max_dash_power);
        if self.save_recovery {
            power = safety_dash_power(p, cfg, power);
        }
        Some(dash_command(b, power, 0.0))
    }

    /// `doAdjustDash`: a side dash (±45°, ±90°, never straight ahead) when the target is near and
    /// off to the side.
    fn omni_dash(&self, b: Body<'_>, target: Vec2, inertia: Vec2, cycles: u32) -> Option<Command> {
        let Body { state, cfg, me } = b;
        let p = &state.players[me];
        let ty = ptype(cfg, p);
        let rel = target - inertia;
        let reach = self.dist_thr + self.omni_dash_dist;
        if rel.length_squared() > reach * reach {
            return None;
        }
        let rel_b = rel.rotate(Vec2::from_angle(-p.body));
        if rel_b.y.abs() < self.dist_thr {
            return None;
        }
        let target_angle = rel_b.angle() / DEG;
        if target_angle.abs() < self.dir_thr {
            return None;
        }
        let d = ty.player_decay;
        let thr_value = recover_thr_value(cfg);
        // (cycles used, final distance, first power, direction)
        let mut best: Option<(u32, f64, f64, f64)> = None;
        for dir in [-90.0f64, -45.0, 45.0, 90.0] {
            if dir.abs() > 100.0 || (normalize_angle((dir - target_angle) * DEG) / DEG).abs() > 90.0
            {
                continue;
            }
            let u = Vec2::polar(1.0, dir * DEG);
            let rate = p.effort * ty.dash_power_rate * dash_dir_rate(cfg, dir);
            let mut off = Vec2::ZERO; // displacement of the final inertia point by the dashes
            let mut stamina = p.stamina;
            let mut first = None;
            let mut used = 0;
            for c in 0..cycles.min(3) {
                let need = (rel_b - off).dot(u);
                let accel = first_term_geom(need, d, cycles - c);
                if accel < 0.01 {
                    break;
                }
                let available = if self.save_recovery {
                    (stamina - thr_value - 1.0).max(0.0)
                } else {
                    stamina + ty.extra_stamina
                };
                let power = available
                    .min(self.max_power)
                    .min(accel / rate)
                    .min(cfg.dash.max_dash_power);
                if c == 0 {
                    first = Some(power);
                }
                let a = power * rate;
                off += u * (a * (1.0 - d.powi((cycles - c) as i32)) / (1.0 - d));
                stamina -= power;
                used = c + 1;
            }
            let Some(first) = first else { continue };
            if first < 1.0 {
                continue;
            }
            let last = (rel_b - off).length();
            if last < self.dist_thr {
                let better = match best {
                    None => true,
                    Some((bu, bl, _, _)) => used < bu || (used == bu && last < bl - 1e-9),
                };
                if better {
                    best = Some((used, last, first, dir));
                }
            }
        }
        best.map(|(_, _, power, dir)| dash_command(b, power, dir))
    }
}

/// `checkGoalPost`: if the straight path to `target` passes within player_size + post radius + 0.2
/// of the nearer post of the player's own goal, go to a side point of that post instead (on the
/// side the body is turned to).
pub(super) fn avoid_own_goal_posts(
    p: &PlayerState,
    ty: &PlayerType,
    cfg: &SimConfig,
    target: Vec2,
) -> Vec2 {
    let s = side_sign(p.id.side);
    let collision = ty.player_size + GOAL_POST_RADIUS + 0.2;
    let post_x = s * -(HALF_LENGTH - GOAL_POST_RADIUS);
    let post_y = GOAL_HALF_WIDTH + GOAL_POST_RADIUS;
    let (a, b) = (Vec2::new(post_x, -post_y), Vec2::new(post_x, post_y));
    let post = if p.pos.distance_squared(a) < p.pos.distance_squared(b) {
        a
    } else {
        b
    };
    if p.pos.distance(post) > collision + real_speed_max(cfg, ty) + 0.5 {
        return target;
    }
    // Closest point of the segment pos→target to the post.
    let seg = target - p.pos;
    let len2 = seg.length_squared();
    let t = if len2 > 0.0 {
        ((post - p.pos).dot(seg) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    if (p.pos + seg * t).distance(post) >= collision {
        return target;
    }
    let post_angle = (post - p.pos).angle();
    let side = if normalize_angle(p.body - post_angle) > 0.0 {
        PI / 2.0
    } else {
        -PI / 2.0
    };
    post + Vec2::polar(collision + 0.1, post_angle + side)
}

/// Body_GoToPoint2010 with librcsc's defaults ([`GoToPoint::new`]). `None` means librcsc's dummy
/// `turn 0` and a failed behaviour.
pub fn go_to_point(b: Body<'_>, target: Vec2, dist_thr: f64, max_power: f64) -> Option<Command> {
    GoToPoint::new(target, dist_thr, max_power).command(b)
}

// ---------------------------------------------------------------------------------------------
// Reach estimates of other players (librcsc's FieldAnalyzer / PlayerType helpers)
// ---------------------------------------------------------------------------------------------
