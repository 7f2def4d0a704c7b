//! CPU-only checks of `render::scene()`: where things land in pixels and in which colour.
//! No GPU needed; runs everywhere.
#![cfg(feature = "render")]

use crate::common::known_state;
use halffield::render::scene::view_bounds;
use halffield::render::{Rgba, Shape, Style, View, scene};
use halffield::sim::state::Vec2;

fn discs(sc: &halffield::render::Scene, color: Rgba) -> Vec<(Vec2, f64)> {
    sc.shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Disc {
                center,
                radius,
                color: c,
            } if *c == color => Some((*center, *radius)),
            _ => None,
        })
        .collect()
}

#[test]
fn half_field_view_fits_and_centres_the_field() {
    let style = Style::default();
    let sc = scene(&known_state(), &style);
    let (min, max) = view_bounds(&style);
    let a = sc.to_px(min);
    let b = sc.to_px(max);
    // The view fills one dimension exactly and is centred in the other.
    let fills_w = a[0].abs() < 1e-3 && (b[0] - 640.0).abs() < 1e-3;
    let fills_h = a[1].abs() < 1e-3 && (b[1] - 416.0).abs() < 1e-3;
    assert!(fills_w || fills_h, "{a:?} {b:?}");
    assert!((a[0] + b[0] - 640.0).abs() < 1e-3 && (a[1] + b[1] - 416.0).abs() < 1e-3);
    // Goal on the right: the goal line maps right of the halfway line.
    let dx = sc.to_px(Vec2::new(52.5, 0.0))[0] - sc.to_px(Vec2::ZERO)[0];
    assert!((dx as f64 - 52.5 * sc.scale).abs() < 1e-3 && dx > 0.0);
}

#[test]
fn ball_and_players_land_where_expected_with_their_colours() {
    let style = Style::default();
    let sc = scene(&known_state(), &style);
    // (The penalty spot is white too; the ball is the disc of the ball's radius.)
    let balls: Vec<_> = discs(&sc, style.ball)
        .into_iter()
        .filter(|d| d.1 == style.ball_radius)
        .collect();
    assert_eq!(balls.len(), 1);
    assert_eq!(balls[0].0, Vec2::new(30.0, 10.0));
    let p = sc.to_px(balls[0].0);
    // scale = min(640 / (52.5 + 2.44 + 6), 416 / 74) = 416 / 74 px/m; the field is centred in x.
    let k = 416.0 / 74.0;
    let x0 = (640.0 - (60.94 * k)) / 2.0;
    assert!((p[0] as f64 - (x0 + 33.0 * k)).abs() < 1e-3, "{p:?}");
    assert!((p[1] as f64 - (37.0 + 10.0) * k).abs() < 1e-3, "{p:?}");
    assert_eq!(discs(&sc, style.offense).len(), 1);
    let g = discs(&sc, style.goalie);
    assert_eq!(g.len(), 1);
    assert_eq!(g[0].0, Vec2::new(50.0, 0.0));
    assert!(
        discs(&sc, style.defense).is_empty(),
        "the goalie uses the goalie colour"
    );
    // Two posts of the right goal in the half view, four in the full view.
    assert_eq!(discs(&sc, style.posts).len(), 2);
    let full = Style {
        view: View::FullField,
        ..Style::default()
    };
    assert_eq!(discs(&scene(&known_state(), &full), full.posts).len(), 4);
    // The ball is drawn after the players (on top).
    let last_disc = sc
        .shapes
        .iter()
        .rev()
        .find_map(|s| match s {
            Shape::Disc { color, .. } => Some(*color),
            _ => None,
        })
        .unwrap();
    assert_eq!(last_disc, style.ball);
}

#[test]
fn labels_carry_the_cycle_and_body_ticks_point_along_the_body() {
    let style = Style::default();
    let sc = scene(&known_state(), &style);
    let text: Vec<&str> = sc
        .shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Text { text, .. } => Some(text.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(text, ["CYCLE 42  TRIAL 0"]);
    // The goalie faces −x: its tick ends left of its centre.
    let tick_end = sc.shapes.iter().find_map(|s| match s {
        Shape::Polyline { points, .. }
            if points.len() == 2 && points[0] == Vec2::new(50.0, 0.0) =>
        {
            Some(points[1])
        }
        _ => None,
    });
    let e = tick_end.expect("a body tick from the goalie's centre");
    assert!((e.x - (50.0 - style.player_radius)).abs() < 1e-9 && e.y.abs() < 1e-9);
    let no_labels = Style {
        labels: false,
        ..Style::default()
    };
    assert!(
        !scene(&known_state(), &no_labels)
            .shapes
            .iter()
            .any(|s| matches!(s, Shape::Text { .. }))
    );
}

#[test]
fn scene_is_pure_and_tessellates_inside_the_frame() {
    let s = known_state();
    let before = s.clone();
    let a = scene(&s, &Style::default());
    let b = scene(&s, &Style::default());
    assert_eq!(a, b);
    assert_eq!(s, before);
    let v = a.tessellate(true);
    assert_eq!(a.tessellate(false).len() % 3, 0);
    assert!(v.len() > 1000 && v.len().is_multiple_of(3));
    assert!(
        v.iter()
            .all(|v| v.pos.iter().all(|c| c.is_finite() && c.abs() <= 1.05))
    );
}
