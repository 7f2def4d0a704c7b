//! `scene(&MatchState, &Style) -> Scene`: what to draw, in field metres, computed on the CPU.
//!
//! # How it works
//! 1. The view (half or full field plus a margin) is fitted into the frame, keeping the aspect ratio
//!    (metres are square), and centred: [`Scene::to_px`] maps metres to pixels. +x is to the right
//!    (the HFO goal is on the right), +y is down, as in rcssserver's frame and its monitor.
//! 2. Shapes are listed back to front: grass, goal mouth, lines, areas, posts, trails, players
//!    (kickable ring, disc, outline, body tick), the ball, then text overlays in pixel coordinates.
//! 3. Nothing here touches a GPU, so the layout is testable anywhere (`tests/render_scene.rs`).

use crate::render::style::{Rgba, Style, View};
use crate::sim::Vec2Ext;
use crate::sim::field::{
    CENTER_CIRCLE_RADIUS, GOAL_AREA_LENGTH, GOAL_AREA_WIDTH, GOAL_DEPTH, GOAL_HALF_WIDTH,
    HALF_LENGTH, HALF_WIDTH, PENALTY_AREA_LENGTH, PENALTY_AREA_WIDTH, PENALTY_SPOT_DIST, POSTS,
};
use crate::sim::state::{MatchState, Side, Vec2};

/// One drawable primitive. Coordinates are field metres unless the variant says pixels.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Axis-aligned filled rectangle, metres.
    Rect {
        /// Corner with the smaller coordinates.
        min: Vec2,
        /// Corner with the larger coordinates.
        max: Vec2,
        /// Fill.
        color: Rgba,
    },
    /// Axis-aligned filled rectangle in pixels (overlays: colour bars, legends).
    PixelRect {
        /// Top-left, px.
        min: [f32; 2],
        /// Bottom-right, px.
        max: [f32; 2],
        /// Fill.
        color: Rgba,
    },
    /// Filled disc.
    Disc {
        /// Centre, m.
        center: Vec2,
        /// Radius, m.
        radius: f64,
        /// Fill.
        color: Rgba,
    },
    /// Circle outline.
    Ring {
        /// Centre, m.
        center: Vec2,
        /// Radius, m.
        radius: f64,
        /// Stroke width, px.
        width_px: f32,
        /// Stroke colour.
        color: Rgba,
    },
    /// Open polyline (two points make a segment).
    Polyline {
        /// Points, m.
        points: Vec<Vec2>,
        /// Stroke width, px.
        width_px: f32,
        /// Stroke colour.
        color: Rgba,
        /// Join the last point to the first.
        closed: bool,
    },
    /// Text in the built-in 5×7 bitmap font, top-left anchored, pixels.
    Text {
        /// Top-left corner, px.
        pos: [f32; 2],
        /// Pixel size of one font dot.
        scale: f32,
        /// Colour.
        color: Rgba,
        /// The text (upper-cased; unknown characters draw as blanks).
        text: String,
    },
}

/// A frame's worth of shapes and the metres → pixels mapping.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Frame width, px.
    pub width: u32,
    /// Frame height, px.
    pub height: u32,
    /// Clear colour.
    pub background: Rgba,
    /// Field point drawn at pixel (0, 0), m.
    pub origin: Vec2,
    /// Pixels per metre.
    pub scale: f64,
    /// Shapes, back to front.
    pub shapes: Vec<Shape>,
}

impl Scene {
    /// An empty scene showing the field rectangle `[min, max]` (m) centred in a `width`×`height` frame.
    pub fn fitted(width: u32, height: u32, min: Vec2, max: Vec2, background: Rgba) -> Scene {
        let (w, h) = (width.max(1) as f64, height.max(1) as f64);
        let (dx, dy) = ((max.x - min.x).max(1e-9), (max.y - min.y).max(1e-9));
        let scale = (w / dx).min(h / dy);
        let centre = Vec2::new((min.x + max.x) / 2.0, (min.y + max.y) / 2.0);
        Scene {
            width,
            height,
            background,
            origin: centre - Vec2::new(w / 2.0 / scale, h / 2.0 / scale),
            scale,
            shapes: Vec::new(),
        }
    }

    /// Pixel coordinates (x right, y down; pixel centres at +0.5) of a field point.
    pub fn to_px(&self, p: Vec2) -> [f32; 2] {
        [
            ((p.x - self.origin.x) * self.scale) as f32,
            ((p.y - self.origin.y) * self.scale) as f32,
        ]
    }

    /// Adds a text overlay at a pixel position.
    pub fn push_text(&mut self, pos: [f32; 2], scale: f32, color: Rgba, text: impl Into<String>) {
        self.shapes.push(Shape::Text {
            pos,
            scale,
            color,
            text: text.into(),
        });
    }

    /// Adds a caption line under the cycle label (e.g. the episode's status).
    pub fn with_caption(mut self, style: &Style, line: usize, text: &str) -> Scene {
        let s = style.text_scale;
        self.push_text(
            [6.0 * s / 2.0, (4.0 + 10.0 * line as f32) * s],
            s,
            style.text,
            text,
        );
        self
    }
}

fn line(a: Vec2, b: Vec2, style: &Style) -> Shape {
    Shape::Polyline {
        points: vec![a, b],
        width_px: style.line_px,
        color: style.lines,
        closed: false,
    }
}

fn rect_outline(min: Vec2, max: Vec2, style: &Style) -> Shape {
    Shape::Polyline {
        points: vec![min, Vec2::new(max.x, min.y), max, Vec2::new(min.x, max.y)],
        width_px: style.line_px,
        color: style.lines,
        closed: true,
    }
}

/// Points of a circular arc from angle `a0` to `a1` (rad).
fn arc(center: Vec2, radius: f64, a0: f64, a1: f64, n: usize) -> Vec<Vec2> {
    (0..=n)
        .map(|i| center + Vec2::polar(radius, a0 + (a1 - a0) * i as f64 / n as f64))
        .collect()
}

/// The field markings of one goal end; `s` = +1 for the right (HFO) goal, −1 for the left.
fn goal_end(shapes: &mut Vec<Shape>, s: f64, style: &Style) {
    let gx = s * HALF_LENGTH;
    // Goal mouth behind the line.
    let (x0, x1) = if s > 0.0 {
        (gx, gx + GOAL_DEPTH)
    } else {
        (gx - GOAL_DEPTH, gx)
    };
    shapes.push(Shape::Rect {
        min: Vec2::new(x0, -GOAL_HALF_WIDTH),
        max: Vec2::new(x1, GOAL_HALF_WIDTH),
        color: style.goal,
    });
    let pa = gx - s * PENALTY_AREA_LENGTH;
    shapes.push(rect_outline(
        Vec2::new(pa.min(gx), -PENALTY_AREA_WIDTH / 2.0),
        Vec2::new(pa.max(gx), PENALTY_AREA_WIDTH / 2.0),
        style,
    ));
    let ga = gx - s * GOAL_AREA_LENGTH;
    shapes.push(rect_outline(
        Vec2::new(ga.min(gx), -GOAL_AREA_WIDTH / 2.0),
        Vec2::new(ga.max(gx), GOAL_AREA_WIDTH / 2.0),
        style,
    ));
    // Penalty spot and the arc outside the penalty area (cos θ = (16.5 − 11) / 9.15).
    let spot = Vec2::new(gx - s * PENALTY_SPOT_DIST, 0.0);
    shapes.push(Shape::Disc {
        center: spot,
        radius: 0.25,
        color: style.lines,
    });
    let t = ((PENALTY_AREA_LENGTH - PENALTY_SPOT_DIST) / CENTER_CIRCLE_RADIUS).acos();
    let base = if s > 0.0 { std::f64::consts::PI } else { 0.0 };
    shapes.push(Shape::Polyline {
        points: arc(spot, CENTER_CIRCLE_RADIUS, base - t, base + t, 24),
        width_px: style.line_px,
        color: style.lines,
        closed: false,
    });
}

/// The field region (m) a view shows, margin included.
pub fn view_bounds(style: &Style) -> (Vec2, Vec2) {
    let m = style.margin;
    let x_max = HALF_LENGTH + GOAL_DEPTH + m;
    let x_min = match style.view {
        View::HalfField => -m,
        View::FullField => -x_max,
    };
    (
        Vec2::new(x_min, -HALF_WIDTH - m),
        Vec2::new(x_max, HALF_WIDTH + m),
    )
}

/// The pitch alone (no players or ball), as a scene to draw on.
pub fn field_scene(style: &Style) -> Scene {
    let (min, max) = view_bounds(style);
    let mut sc = Scene::fitted(style.width, style.height, min, max, style.grass);
    push_field(&mut sc.shapes, style);
    sc
}

/// Field lines, goals and posts, for the style's view.
pub fn push_field(shapes: &mut Vec<Shape>, style: &Style) {
    let full = style.view == View::FullField;
    let x0 = if full { -HALF_LENGTH } else { 0.0 };
    shapes.push(rect_outline(
        Vec2::new(x0, -HALF_WIDTH),
        Vec2::new(HALF_LENGTH, HALF_WIDTH),
        style,
    ));
    shapes.push(line(
        Vec2::new(0.0, -HALF_WIDTH),
        Vec2::new(0.0, HALF_WIDTH),
        style,
    ));
    let half = std::f64::consts::FRAC_PI_2;
    let (a0, a1) = if full {
        (-std::f64::consts::PI, std::f64::consts::PI)
    } else {
        (-half, half)
    };
    shapes.push(Shape::Polyline {
        points: arc(Vec2::ZERO, CENTER_CIRCLE_RADIUS, a0, a1, 48),
        width_px: style.line_px,
        color: style.lines,
        closed: false,
    });
    goal_end(shapes, 1.0, style);
    if full {
        goal_end(shapes, -1.0, style);
    }
    for p in POSTS {
        if full || p.x > 0.0 {
            shapes.push(Shape::Disc {
                center: p,
                radius: style.post_radius,
                color: style.posts,
            });
        }
    }
}

/// Players (kickable ring when the style has one, disc, outline, body tick) and the ball.
pub fn push_players_and_ball(shapes: &mut Vec<Shape>, state: &MatchState, style: &Style) {
    for p in &state.players {
        let fill = if p.goalie {
            style.goalie
        } else if p.id.side == Side::Left {
            style.offense
        } else {
            style.defense
        };
        if let Some(kr) = style.kickable_radius {
            shapes.push(Shape::Ring {
                center: p.pos,
                radius: kr,
                width_px: 1.0,
                color: style.kickable,
            });
        }
        shapes.push(Shape::Disc {
            center: p.pos,
            radius: style.player_radius,
            color: fill,
        });
        shapes.push(Shape::Ring {
            center: p.pos,
            radius: style.player_radius,
            width_px: 1.0,
            color: style.player_outline,
        });
        shapes.push(Shape::Polyline {
            points: vec![p.pos, p.pos + Vec2::polar(style.player_radius, p.body)],
            width_px: 1.5,
            color: style.player_outline,
            closed: false,
        });
    }
    shapes.push(Shape::Disc {
        center: state.ball.pos,
        radius: style.ball_radius,
        color: style.ball,
    });
    shapes.push(Shape::Ring {
        center: state.ball.pos,
        radius: style.ball_radius,
        width_px: 1.0,
        color: style.ball_outline,
    });
}

/// The cycle / trial label in the top-left corner (when `style.labels`).
pub fn push_labels(sc: &mut Scene, state: &MatchState, style: &Style) {
    if style.labels {
        let s = style.text_scale;
        let text = format!("CYCLE {}  TRIAL {}", state.time, state.referee.trials);
        sc.push_text([3.0 * s, 4.0 * s], s, style.text, text);
    }
}

/// The scene of one state: pitch, goals with posts, players, ball and (if enabled) labels.
pub fn scene(state: &MatchState, style: &Style) -> Scene {
    let mut sc = field_scene(style);
    push_players_and_ball(&mut sc.shapes, state, style);
    push_labels(&mut sc, state, style);
    sc
}

/// Like [`scene`] for the last state of `history`, with trails through the last `style.trail_len`
/// positions of the ball and of every player.
pub fn scene_with_trails(history: &[MatchState], style: &Style) -> Option<Scene> {
    let state = history.last()?;
    let mut sc = field_scene(style);
    push_trails(&mut sc.shapes, history, style);
    push_players_and_ball(&mut sc.shapes, state, style);
    push_labels(&mut sc, state, style);
    Some(sc)
}

/// Trails through the last `style.trail_len` positions in `history` of the ball and of every
/// player of its last state.
pub fn push_trails(shapes: &mut Vec<Shape>, history: &[MatchState], style: &Style) {
    let Some(state) = history.last() else { return };
    let from = history.len().saturating_sub(style.trail_len + 1);
    let recent = &history[from..];
    if recent.len() > 1 {
        shapes.push(Shape::Polyline {
            points: recent.iter().map(|s| s.ball.pos).collect(),
            width_px: 1.5,
            color: style.trail,
            closed: false,
        });
        for p in &state.players {
            let pts: Vec<Vec2> = recent
                .iter()
                .filter_map(|s| s.player(p.id).map(|q| q.pos))
                .collect();
            shapes.push(Shape::Polyline {
                points: pts,
                width_px: 1.5,
                color: style.trail,
                closed: false,
            });
        }
    }
}
