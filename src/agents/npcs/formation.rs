//! Agent2D's formation: the home position of each player as a function of the ball.
//!
//! # How it works
//! HFO launches its "base" team with `--config_dir formations-dt` (`bin/Teams.py`, `Agent2d`),
//! and `Strategy::getFormation` picks `normal-`, `offense-` or `defense-formation.conf` by the
//! situation in PlayOn; in HFO's copy the three files are identical, so one formation is used in
//! every situation. It is a librcsc `FormationDT` (`rcsc/formation/formation_dt.cpp`): 115 samples,
//! each a ball position with the 11 home positions that go with it, all in the team's own frame
//! (own goal at x = −52.5). `SAMPLES` holds them as the conf file gives them (data, not code).
//!
//! 1. **Triangulation.** librcsc triangulates the samples' ball positions (Delaunay,
//!    `rcsc/geom/delaunay_triangulation.cpp`). We build the Delaunay triangulation once, on first
//!    use, with our own Bowyer–Watson insertion in sample order (a point on a circumcircle does
//!    not break the triangle, so cocircular sample grids are split as the insertion order leaves
//!    them; librcsc's choice there may differ, which moves a home position only inside the
//!    cocircular quadrilateral, between two linear interpolations of the same four samples).
//! 2. **Interpolation.** `FormationDT::interpolate` finds the triangle containing the ball and
//!    interpolates the three samples' positions along the line from one vertex through the ball
//!    to the opposite edge — which is exactly linear (barycentric) interpolation, as computed
//!    here. A ball outside every triangle (beyond the samples' hull, ±54.5 × ±36) takes the nearest
//!    sample's positions, as librcsc's `findNearestVertex` fallback does.
//! 3. **The focus point** is `Strategy::updatePosition`'s: the ball's inertia point after
//!    `min(self, teammate, opponent reach cycles)` cycles, in the team's own frame
//!    ([`focus_point`]).

use std::sync::OnceLock;

use crate::sim::state::Vec2;

#[path = "formation_samples.rs"]
mod samples;
use samples::SAMPLES;

/// The triangles (indices into [`SAMPLES`]) of the samples' Delaunay triangulation.
fn triangles() -> &'static [[u16; 3]] {
    static TRIS: OnceLock<Vec<[u16; 3]>> = OnceLock::new();
    TRIS.get_or_init(|| {
        let pts: Vec<Vec2> = SAMPLES
            .iter()
            .map(|s| Vec2::new(s[0][0], s[0][1]))
            .collect();
        delaunay(&pts)
    })
}

/// How far [`triangle_boxes`] widen each triangle's bounding box, m. `weights` accepts a point
/// only if its three barycentric weights are ≥ −10⁻⁹, which holds within
/// 10⁻⁹·|2a − b − c| (< 10⁻⁶ m for samples within ±55 × ±36) of the triangle; a point farther
/// than this margin outside the box is therefore rejected by `weights` anyway.
const BOX_MARGIN: f64 = 1e-3;

/// The bounding boxes `[min x, min y, max x, max y]` of [`triangles`] (same order), widened by
/// [`BOX_MARGIN`]: a cheap test that skips the triangles that cannot contain the ball. They
/// depend on the fixed samples only, so they are built once with the triangulation.
fn triangle_boxes() -> &'static [[f64; 4]] {
    static BOXES: OnceLock<Vec<[f64; 4]>> = OnceLock::new();
    BOXES.get_or_init(|| {
        triangles()
            .iter()
            .map(|t| {
                let mut b = [
                    f64::INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::NEG_INFINITY,
                ];
                for &k in t {
                    let s = SAMPLES[k as usize][0];
                    b[0] = b[0].min(s[0]);
                    b[1] = b[1].min(s[1]);
                    b[2] = b[2].max(s[0]);
                    b[3] = b[3].max(s[1]);
                }
                [
                    b[0] - BOX_MARGIN,
                    b[1] - BOX_MARGIN,
                    b[2] + BOX_MARGIN,
                    b[3] + BOX_MARGIN,
                ]
            })
            .collect()
    })
}

/// The first triangle (in [`triangles`] order) containing `p` and `p`'s weights in it: the
/// triangles whose widened box misses `p` are skipped without computing their weights.
fn containing(p: Vec2) -> Option<([u16; 3], [f64; 3])> {
    triangles()
        .iter()
        .zip(triangle_boxes())
        .filter(|(_, b)| p.x >= b[0] && p.y >= b[1] && p.x <= b[2] && p.y <= b[3])
        .find_map(|(&t, _)| weights(t, p).map(|w| (t, w)))
}

/// Circumcircle (centre, squared radius) of a triangle; `None` if degenerate.
fn circumcircle(a: Vec2, b: Vec2, c: Vec2) -> Option<(Vec2, f64)> {
    let d = 2.0 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
    if d.abs() < 1e-12 {
        return None;
    }
    let (a2, b2, c2) = (
        a.x * a.x + a.y * a.y,
        b.x * b.x + b.y * b.y,
        c.x * c.x + c.y * c.y,
    );
    let ux = (a2 * (b.y - c.y) + b2 * (c.y - a.y) + c2 * (a.y - b.y)) / d;
    let uy = (a2 * (c.x - b.x) + b2 * (a.x - c.x) + c2 * (b.x - a.x)) / d;
    let u = Vec2::new(ux, uy);
    let r2 = (a.x - ux).powi(2) + (a.y - uy).powi(2);
    Some((u, r2))
}

/// Bowyer–Watson Delaunay triangulation of `pts` (no duplicates), inserted in order.
fn delaunay(pts: &[Vec2]) -> Vec<[u16; 3]> {
    let n = pts.len();
    let mut all: Vec<Vec2> = pts.to_vec();
    // A super triangle far outside the samples (they lie within ±55 × ±36).
    all.push(Vec2::new(-1.0e4, -1.0e4));
    all.push(Vec2::new(1.0e4, -1.0e4));
    all.push(Vec2::new(0.0, 1.0e4));
    let mut tris: Vec<[usize; 3]> = vec![[n, n + 1, n + 2]];
    for (i, &p) in pts.iter().enumerate() {
        let mut bad = Vec::new();
        let mut keep = Vec::with_capacity(tris.len() + 2);
        for t in tris.drain(..) {
            let inside = circumcircle(all[t[0]], all[t[1]], all[t[2]]).is_some_and(|(c, r2)| {
                let d2 = (p.x - c.x).powi(2) + (p.y - c.y).powi(2);
                d2 < r2 * (1.0 - 1e-9)
            });
            if inside { bad.push(t) } else { keep.push(t) }
        }
        // The cavity's boundary: edges of bad triangles that no other bad triangle shares.
        let mut edges: Vec<(usize, usize)> = Vec::new();
        for t in &bad {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                if let Some(k) = edges
                    .iter()
                    .position(|&(x, y)| (x == b && y == a) || (x == a && y == b))
                {
                    edges.swap_remove(k);
                } else {
                    edges.push((a, b));
                }
            }
        }
        for (a, b) in edges {
            keep.push([a, b, i]);
        }
        tris = keep;
    }
    tris.into_iter()
        .filter(|t| t.iter().all(|&v| v < n))
        .map(|t| [t[0] as u16, t[1] as u16, t[2] as u16])
        .collect()
}

/// Barycentric weights of `p` in triangle `t`, if `p` lies inside (or on) it.
fn weights(t: [u16; 3], p: Vec2) -> Option<[f64; 3]> {
    let v = |k: usize| {
        let s = SAMPLES[t[k] as usize][0];
        Vec2::new(s[0], s[1])
    };
    let (a, b, c) = (v(0), v(1), v(2));
    let det = (b.y - c.y) * (a.x - c.x) + (c.x - b.x) * (a.y - c.y);
    if det.abs() < 1e-12 {
        return None;
    }
    let w0 = ((b.y - c.y) * (p.x - c.x) + (c.x - b.x) * (p.y - c.y)) / det;
    let w1 = ((c.y - a.y) * (p.x - c.x) + (a.x - c.x) * (p.y - c.y)) / det;
    let w2 = 1.0 - w0 - w1;
    let eps = -1e-9;
    (w0 >= eps && w1 >= eps && w2 >= eps).then_some([w0, w1, w2])
}

/// The home position of uniform number `unum` (1–11) for the ball (focus point) at `ball`, both
/// in the team's own frame (own goal at x = −52.5); `None` for a unum outside 1–11.
pub fn home_position(unum: u8, ball: Vec2) -> Option<Vec2> {
    if !(1..=11).contains(&unum) {
        return None;
    }
    let u = unum as usize;
    let pos = |s: usize| Vec2::new(SAMPLES[s][u][0], SAMPLES[s][u][1]);
    if let Some((t, w)) = containing(ball) {
        let mut r = Vec2::new(0.0, 0.0);
        for k in 0..3 {
            r += pos(t[k] as usize) * w[k];
        }
        return Some(r);
    }
    // Outside the samples' hull: the nearest sample (librcsc's `findNearestVertex`).
    let nearest = (0..SAMPLES.len()).min_by(|&a, &b| {
        let d =
            |s: usize| (SAMPLES[s][0][0] - ball.x).powi(2) + (SAMPLES[s][0][1] - ball.y).powi(2);
        d(a).total_cmp(&d(b))
    })?;
    Some(pos(nearest))
}

/// `Strategy::updatePosition`'s focus point: the ball (at `ball` with velocity `vel`, decay
/// `decay`) after `step` cycles of free motion, `step` = min(self, teammate, opponent reach)
/// capped at 1000 as there. Frame-agnostic (the caller converts to the team's own frame).
pub fn focus_point(ball: Vec2, vel: Vec2, decay: f64, step: u32) -> Vec2 {
    let step = step.min(1000) as i32;
    ball + vel * ((1.0 - decay.powi(step)) / (1.0 - decay))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The triangles tile the samples' hull (the 109 × 72 rectangle of the corner samples): every
    /// triangle has positive area, and the areas sum to the hull's.
    #[test]
    fn the_triangulation_tiles_the_hull() {
        let tris = triangles();
        let mut sum = 0.0;
        for &t in tris {
            let v =
                |k: usize| Vec2::new(SAMPLES[t[k] as usize][0][0], SAMPLES[t[k] as usize][0][1]);
            let (a, b, c) = (v(0), v(1), v(2));
            let area = 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y)).abs();
            assert!(area > 1e-9, "degenerate triangle {t:?}");
            sum += area;
        }
        assert!((sum - 109.0 * 72.0).abs() < 1e-6, "area {sum}");
    }

    /// The box-filtered search finds the same triangle and weights as trying every triangle in
    /// order, on a 0.25 m grid over and beyond the samples' hull and on the samples themselves.
    #[test]
    fn the_box_filter_finds_the_same_triangle() {
        let plain = |p: Vec2| {
            triangles()
                .iter()
                .find_map(|&t| weights(t, p).map(|w| (t, w)))
        };
        let mut points: Vec<Vec2> = SAMPLES
            .iter()
            .map(|s| Vec2::new(s[0][0], s[0][1]))
            .collect();
        for i in 0..=460 {
            for j in 0..=312 {
                points.push(Vec2::new(-57.5 + 0.25 * i as f64, -39.0 + 0.25 * j as f64));
            }
        }
        for p in points {
            assert_eq!(containing(p), plain(p), "at {p:?}");
        }
    }

    /// At a sample's ball position the formation gives that sample's positions exactly, and
    /// between samples it interpolates linearly (the midpoint of an edge is the mean).
    #[test]
    fn samples_are_reproduced_and_interpolated() {
        for s in SAMPLES.iter() {
            for u in 1..=11u8 {
                let p = home_position(u, Vec2::new(s[0][0], s[0][1])).unwrap();
                let e = Vec2::new(s[u as usize][0], s[u as usize][1]);
                assert!(
                    (p - e).length() < 1e-6,
                    "unum {u} at {:?}: {p:?} vs {e:?}",
                    s[0]
                );
            }
        }
        let t = triangles()[0];
        let (a, b) = (SAMPLES[t[0] as usize], SAMPLES[t[1] as usize]);
        let mid = Vec2::new((a[0][0] + b[0][0]) / 2.0, (a[0][1] + b[0][1]) / 2.0);
        let p = home_position(2, mid).unwrap();
        let e = Vec2::new((a[2][0] + b[2][0]) / 2.0, (a[2][1] + b[2][1]) / 2.0);
        assert!((p - e).length() < 1e-6);
        assert_eq!(home_position(0, mid), None);
        assert_eq!(home_position(12, mid), None);
    }
}
