//! CPU triangulation: a [`Scene`] becomes one triangle list (one vertex buffer per frame).
//!
//! # How it works
//! 1. Every shape is mapped to pixels with [`Scene::to_px`] first, so stroke widths and circle
//!    segment counts are chosen in pixels (about one segment per 2 px of circumference).
//! 2. Discs are fans, rings are strips between r − w/2 and r + w/2, polylines are one quad per
//!    segment, text is one quad per font dot.
//! 3. Vertices are emitted in normalised device coordinates with `Unorm8x4` colours; MSAA in the
//!    renderer does the anti-aliasing, so no coverage is computed here.

use crate::render::font;
use crate::render::scene::{Scene, Shape};
use crate::render::style::Rgba;

/// One vertex: position in normalised device coordinates and an sRGB colour.
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Vertex {
    /// x, y in [−1, 1] (y up).
    pub pos: [f32; 2],
    /// Straight-alpha sRGB colour.
    pub color: [u8; 4],
}

struct Tess<'a> {
    out: &'a mut Vec<Vertex>,
    sx: f32,
    sy: f32,
}

impl Tess<'_> {
    #[inline]
    fn v(&mut self, p: [f32; 2], c: Rgba) {
        self.out.push(Vertex {
            pos: [p[0] * self.sx - 1.0, 1.0 - p[1] * self.sy],
            color: c.0,
        });
    }
    fn tri(&mut self, a: [f32; 2], b: [f32; 2], c: [f32; 2], col: Rgba) {
        self.v(a, col);
        self.v(b, col);
        self.v(c, col);
    }
    fn quad(&mut self, a: [f32; 2], b: [f32; 2], c: [f32; 2], d: [f32; 2], col: Rgba) {
        self.tri(a, b, c, col);
        self.tri(a, c, d, col);
    }
    fn rect(&mut self, min: [f32; 2], max: [f32; 2], col: Rgba) {
        self.quad(min, [max[0], min[1]], max, [min[0], max[1]], col);
    }
    fn segment(&mut self, a: [f32; 2], b: [f32; 2], w: f32, col: Rgba) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len < 1e-6 {
            return;
        }
        // Extend by half the width at both ends so that polyline corners close.
        let (ux, uy) = (dx / len * w * 0.5, dy / len * w * 0.5);
        let (nx, ny) = (-uy, ux);
        let a = [a[0] - ux, a[1] - uy];
        let b = [b[0] + ux, b[1] + uy];
        self.quad(
            [a[0] + nx, a[1] + ny],
            [b[0] + nx, b[1] + ny],
            [b[0] - nx, b[1] - ny],
            [a[0] - nx, a[1] - ny],
            col,
        );
    }
}

fn segments(r_px: f32) -> usize {
    ((std::f32::consts::TAU * r_px / 2.0).ceil() as usize).clamp(12, 128)
}

/// Appends the triangles of `scene` to `out` (which is not cleared).
pub fn tessellate_into(scene: &Scene, out: &mut Vec<Vertex>) {
    let mut t = Tess {
        out,
        sx: 2.0 / scene.width.max(1) as f32,
        sy: 2.0 / scene.height.max(1) as f32,
    };
    let k = scene.scale as f32;
    for s in &scene.shapes {
        match s {
            Shape::Rect { min, max, color } => {
                t.rect(scene.to_px(*min), scene.to_px(*max), *color);
            }
            Shape::PixelRect { min, max, color } => t.rect(*min, *max, *color),
            Shape::Disc {
                center,
                radius,
                color,
            } => {
                let c = scene.to_px(*center);
                let r = *radius as f32 * k;
                let n = segments(r);
                let mut prev = [c[0] + r, c[1]];
                for i in 1..=n {
                    let a = std::f32::consts::TAU * i as f32 / n as f32;
                    let p = [c[0] + r * a.cos(), c[1] + r * a.sin()];
                    t.tri(c, prev, p, *color);
                    prev = p;
                }
            }
            Shape::Ring {
                center,
                radius,
                width_px,
                color,
            } => {
                let c = scene.to_px(*center);
                let r = *radius as f32 * k;
                let (ri, ro) = ((r - width_px / 2.0).max(0.0), r + width_px / 2.0);
                let n = segments(ro);
                let at = |i: usize, rr: f32| {
                    let a = std::f32::consts::TAU * i as f32 / n as f32;
                    [c[0] + rr * a.cos(), c[1] + rr * a.sin()]
                };
                for i in 0..n {
                    t.quad(at(i, ri), at(i, ro), at(i + 1, ro), at(i + 1, ri), *color);
                }
            }
            Shape::Polyline {
                points,
                width_px,
                color,
                closed,
            } => {
                let px: Vec<[f32; 2]> = points.iter().map(|p| scene.to_px(*p)).collect();
                for w in px.windows(2) {
                    t.segment(w[0], w[1], *width_px, *color);
                }
                if *closed && px.len() > 2 {
                    t.segment(px[px.len() - 1], px[0], *width_px, *color);
                }
            }
            Shape::Text {
                pos,
                scale,
                color,
                text,
            } => {
                let s = *scale;
                font::for_each_dot(text, *pos, s, |x, y| {
                    t.rect([x, y], [x + s, y + s], *color);
                });
            }
        }
    }
}

/// The triangles of `scene` as a fresh vector.
pub fn tessellate(scene: &Scene) -> Vec<Vertex> {
    let mut v = Vec::with_capacity(8192);
    tessellate_into(scene, &mut v);
    v
}
