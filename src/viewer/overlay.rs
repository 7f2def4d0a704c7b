//! The viewer's scene: the headless renderer's field, players and ball, plus optional overlays.
//!
//! # How it works
//! [`viewer_scene`] composes the `render::scene` building blocks — the same shapes the PNG/video
//! exports draw — back to front: grass, the running position heatmap (semi-transparent viridis
//! bins, under the lines), field lines, trails, goalie catchable areas, players with their
//! kickable rings, the ball, and velocity vectors on top. Nothing here needs a window or a GPU.

use crate::render::heatmap::{Heatmap, viridis};
use crate::render::scene::{
    Scene, Shape, push_field, push_players_and_ball, push_trails, view_bounds,
};
use crate::render::style::{Rgba, Style};
use crate::sim::config::{PlayerType, SimConfig};
use crate::sim::state::{MatchState, Vec2};

/// Which overlays are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Overlays {
    /// Kickable area ring around every player (player size + kickable margin + ball size).
    pub kickable: bool,
    /// The goalie's catchable area (every point the catch rectangle can reach).
    pub catchable: bool,
    /// Velocity vectors: from each object to where it would stop with no new command.
    pub velocity: bool,
    /// Trails through the last [`Style::trail_len`] cycles.
    pub trails: bool,
    /// Running position heatmap of the controlled agent (of the ball without one).
    pub heatmap: bool,
}

impl Default for Overlays {
    fn default() -> Self {
        Overlays {
            kickable: true,
            catchable: true,
            velocity: false,
            trails: true,
            heatmap: false,
        }
    }
}

/// Catchable area fill and outline.
const CATCHABLE: Rgba = Rgba([230, 60, 200, 60]);
/// Ball velocity vector.
const BALL_VELOCITY: Rgba = Rgba([255, 140, 0, 255]);
/// Player velocity vectors.
const PLAYER_VELOCITY: Rgba = Rgba([0, 230, 255, 255]);
/// Heatmap bin opacity.
const HEATMAP_ALPHA: u8 = 150;

/// The parameters of player type `ty` (the default type if there is no such type).
fn player_type(cfg: &SimConfig, ty: usize) -> PlayerType {
    cfg.player_types.get(ty).cloned().unwrap_or_default()
}

/// Radius (m) of the disc the catch rectangle of a goalie of type `ty` (length `l` along the
/// catch direction, width `w`) covers over all catch directions: the rectangle's far corner.
pub fn catch_reach(cfg: &SimConfig, ty: usize) -> f64 {
    let l = cfg.catch.catchable_area_l * player_type(cfg, ty).catchable_area_l_stretch;
    let w = cfg.catch.catchable_area_w;
    (l * l + w * w / 4.0).sqrt()
}

/// Kickable distance (m) of the default player type: player size + kickable margin + ball size
/// (HFO's players all have the default type).
pub fn kickable_radius(cfg: &SimConfig) -> f64 {
    cfg.kickable_area(&player_type(cfg, 0))
}

/// Distance travelled with velocity `v` and per-cycle decay `decay` until it stops:
/// `v / (1 − decay)` (the geometric series), as a vector.
fn travel(v: Vec2, decay: f64) -> Vec2 {
    let k = if decay < 1.0 {
        1.0 / (1.0 - decay)
    } else {
        1.0
    };
    Vec2::new(v.x * k, v.y * k)
}

/// The scene of `state` (the last entry of `history`) with the chosen overlays.
pub fn viewer_scene(
    history: &[MatchState],
    heatmap: Option<&Heatmap>,
    overlays: Overlays,
    cfg: &SimConfig,
    style: &Style,
) -> Option<Scene> {
    let state = history.last()?;
    let (min, max) = view_bounds(style);
    let mut sc = Scene::fitted(style.width, style.height, min, max, style.grass);
    // The grass as a shape too: the window clears its surface to the panels' colour.
    sc.shapes.push(Shape::PixelRect {
        min: [0.0, 0.0],
        max: [style.width as f32, style.height as f32],
        color: style.grass,
    });
    if let (true, Some(h)) = (overlays.heatmap, heatmap) {
        push_heatmap(&mut sc.shapes, h);
    }
    push_field(&mut sc.shapes, style);
    if overlays.trails {
        push_trails(&mut sc.shapes, history, style);
    }
    if overlays.catchable {
        for p in state.players.iter().filter(|p| p.goalie) {
            let r = catch_reach(cfg, p.player_type);
            sc.shapes.push(Shape::Disc {
                center: p.pos,
                radius: r,
                color: CATCHABLE,
            });
            sc.shapes.push(Shape::Ring {
                center: p.pos,
                radius: r,
                width_px: 1.0,
                color: CATCHABLE.with_alpha(200),
            });
        }
    }
    let players_style = Style {
        kickable_radius: overlays.kickable.then(|| kickable_radius(cfg)),
        ..style.clone()
    };
    push_players_and_ball(&mut sc.shapes, state, &players_style);
    if overlays.velocity {
        for p in &state.players {
            push_arrow(
                &mut sc.shapes,
                p.pos,
                travel(p.vel, player_type(cfg, p.player_type).player_decay),
                PLAYER_VELOCITY,
            );
        }
        push_arrow(
            &mut sc.shapes,
            state.ball.pos,
            travel(state.ball.vel, cfg.ball.decay),
            BALL_VELOCITY,
        );
    }
    Some(sc)
}

/// A segment from `from` along `d` (skipped when shorter than 5 cm).
fn push_arrow(shapes: &mut Vec<Shape>, from: Vec2, d: Vec2, color: Rgba) {
    if d.x.hypot(d.y) < 0.05 || !(d.x.is_finite() && d.y.is_finite()) {
        return;
    }
    shapes.push(Shape::Polyline {
        points: vec![from, Vec2::new(from.x + d.x, from.y + d.y)],
        width_px: 2.0,
        color,
        closed: false,
    });
}

/// Every visited bin as a translucent rectangle, coloured by its count relative to the largest.
fn push_heatmap(shapes: &mut Vec<Shape>, h: &Heatmap) {
    let peak = h.counts.iter().copied().max().unwrap_or(0);
    if peak == 0 {
        return;
    }
    for iy in 0..h.ny {
        for ix in 0..h.nx {
            let n = h.counts[iy * h.nx + ix];
            if n == 0 {
                continue;
            }
            let c = h.bin_center(ix, iy);
            let half = h.bin / 2.0;
            shapes.push(Shape::Rect {
                min: Vec2::new(c.x - half, c.y - half),
                max: Vec2::new(c.x + half, c.y + half),
                color: viridis(n as f64 / peak as f64).with_alpha(HEATMAP_ALPHA),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hfo::TaskConfig;

    fn state() -> (MatchState, SimConfig) {
        let task = TaskConfig::preset("against-keeper").expect("preset");
        let mut env = crate::hfo::Env::new(task.clone()).expect("env");
        env.reset(Some(3)).expect("reset");
        (env.state().expect("state").clone(), task.sim)
    }

    #[test]
    fn reaches_match_the_server_defaults() {
        let cfg = SimConfig::default();
        assert!((kickable_radius(&cfg) - 1.085).abs() < 1e-12);
        assert!((catch_reach(&cfg, 0) - (1.44f64 + 0.25).sqrt()).abs() < 1e-12);
        assert_eq!(travel(Vec2::new(1.0, 0.0), 0.5).x, 2.0);
    }

    #[test]
    fn overlays_add_shapes_and_keep_the_field() {
        let (st, cfg) = state();
        let style = Style::default();
        let none = Overlays {
            kickable: false,
            catchable: false,
            velocity: false,
            trails: false,
            heatmap: false,
        };
        let plain = viewer_scene(std::slice::from_ref(&st), None, none, &cfg, &style).unwrap();
        let mut field = crate::render::field_scene(&style);
        field.shapes.insert(
            0,
            Shape::PixelRect {
                min: [0.0, 0.0],
                max: [640.0, 416.0],
                color: style.grass,
            },
        );
        // Same field, same players and ball as the headless scene (minus the kickable ring).
        crate::render::scene::push_players_and_ball(
            &mut field.shapes,
            &st,
            &Style {
                kickable_radius: None,
                ..style.clone()
            },
        );
        assert_eq!(plain.shapes, field.shapes);
        let mut moving = st.clone();
        moving.ball.vel = Vec2::new(1.0, 0.0);
        let mut h = Heatmap::new(1.0);
        h.add_point(moving.ball.pos);
        let all = Overlays {
            kickable: true,
            catchable: true,
            velocity: true,
            trails: true,
            heatmap: true,
        };
        let history = vec![st.clone(), moving];
        let full = viewer_scene(&history, Some(&h), all, &cfg, &style).unwrap();
        assert!(full.shapes.len() > plain.shapes.len() + 3);
        assert!(
            full.shapes
                .iter()
                .any(|s| matches!(s, Shape::Polyline { color, .. } if *color == BALL_VELOCITY))
        );
        assert!(viewer_scene(&[], None, all, &cfg, &style).is_none());
    }
}
