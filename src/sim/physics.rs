//! The collision world: the only file that touches rapier/parry types.
//!
//! # How it works
//! 1. Every body is a circle: index 0 is the ball, 1.. are the players (in `MatchState::players`
//!    order). [`CollisionWorld::overlapping_pairs`] takes the current centres and returns the pairs
//!    that overlap *strictly* (rcssserver's `<`), ball–player pairs first in player order, then
//!    player–player pairs `(i, j)`, `i < j`, in lexicographic order: the order in which rcssserver's
//!    `collisions()` visits them, so both backends give bit-identical results.
//! 2. Two interchangeable backends answer the query ([`CollisionBackend`]):
//!    - `Pairwise`: parry2d `intersection_test` between ball shapes over all pairs;
//!    - `RapierPipeline`: rapier2d's collision pipeline (BVH broad phase + narrow phase) over
//!      parent-less sensor colliders whose positions are set every pass.
//!
//!    Either way, every candidate is confirmed with the exact strict distance test, so the backend
//!    changes speed only. `benches/sim_step.rs` measures both; `Pairwise` is the default because it
//!    is faster at 2–23 bodies (figures in the README).
//! 3. [`sweep_posts`] is the swept test of a moving circle against the four goal posts (rcssserver
//!    `object.cpp:175-292`), answered by parry2d ray casts against the post circles grown by the
//!    mover's radius.
//!
//! Motion is never integrated by rapier: rcssserver's update (decay, caps, the −0.1 collision rule,
//! mass-free separation) cannot be expressed by an impulse solver. See `sim/mod.rs`.

use parry::math::Vector;
use parry::query::details::intersection_test_ball_ball;
use parry::query::{Ray, RayCast};
use parry::shape::Ball;
use rapier2d_f64::parry;
use rapier2d_f64::prelude::{
    ActiveCollisionTypes, BroadPhaseBvh, ColliderBuilder, ColliderHandle, ColliderSet,
    CollisionPipeline, IslandManager, NarrowPhase, RigidBodySet,
};

use crate::sim::config::CollisionBackend;
use crate::sim::field::{GOAL_POST_RADIUS, POSTS, nearest_post};
use crate::sim::state::Vec2;

#[inline]
fn to_vector(v: Vec2) -> Vector {
    Vector::new(v.x, v.y)
}

/// rapier's world when the `RapierPipeline` backend is used.
struct RapierWorld {
    pipeline: CollisionPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    handles: Vec<ColliderHandle>,
}

impl RapierWorld {
    fn new(radii: &[f64]) -> RapierWorld {
        let mut colliders = ColliderSet::new();
        let handles = radii
            .iter()
            .enumerate()
            .map(|(i, &r)| {
                colliders.insert(
                    ColliderBuilder::ball(r)
                        .sensor(true)
                        .active_collision_types(ActiveCollisionTypes::all())
                        .user_data(i as u128)
                        .build(),
                )
            })
            .collect();
        RapierWorld {
            pipeline: CollisionPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders,
            handles,
        }
    }

    fn candidates(&mut self, centres: &[Vec2], out: &mut Vec<(usize, usize)>) {
        for (h, c) in self.handles.iter().zip(centres) {
            if let Some(col) = self.colliders.get_mut(*h) {
                col.set_translation(to_vector(*c));
            }
        }
        self.pipeline.step(
            0.0,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &(),
            &(),
        );
        for (h1, h2, touching) in self.narrow_phase.intersection_pairs() {
            if !touching {
                continue;
            }
            let (Some(a), Some(b)) = (self.colliders.get(h1), self.colliders.get(h2)) else {
                continue;
            };
            let (i, j) = (a.user_data as usize, b.user_data as usize);
            out.push((i.min(j), i.max(j)));
        }
    }
}

/// The collision world (scratch, rebuilt from the state every pass; not part of the state).
pub struct CollisionWorld {
    backend: CollisionBackend,
    radii: Vec<f64>,
    shapes: Vec<Ball>,
    rapier: Option<Box<RapierWorld>>,
    pairs: Vec<(usize, usize)>,
}

impl CollisionWorld {
    /// A world for bodies of these radii (index 0 = ball).
    pub fn new(backend: CollisionBackend, radii: &[f64]) -> CollisionWorld {
        CollisionWorld {
            backend,
            radii: radii.to_vec(),
            shapes: radii.iter().map(|&r| Ball::new(r)).collect(),
            rapier: match backend {
                CollisionBackend::Pairwise => None,
                CollisionBackend::RapierPipeline => Some(Box::new(RapierWorld::new(radii))),
            },
            pairs: Vec::with_capacity(radii.len() * radii.len()),
        }
    }

    /// The backend in use.
    pub fn backend(&self) -> CollisionBackend {
        self.backend
    }

    /// Pairs of bodies whose centres are closer than the sum of their radii (strict), in
    /// rcssserver's visiting order. `centres[0]` is the ball.
    pub fn overlapping_pairs(&mut self, centres: &[Vec2]) -> &[(usize, usize)] {
        debug_assert_eq!(centres.len(), self.radii.len());
        self.pairs.clear();
        match self.backend {
            CollisionBackend::Pairwise => {
                for (i, &a) in centres.iter().enumerate() {
                    let ci = to_vector(a);
                    for (j, &b) in centres.iter().enumerate().skip(i + 1) {
                        let c12 = to_vector(b) - ci;
                        if intersection_test_ball_ball(c12, &self.shapes[i], &self.shapes[j]) {
                            self.pairs.push((i, j));
                        }
                    }
                }
            }
            CollisionBackend::RapierPipeline => {
                if let Some(r) = self.rapier.as_mut() {
                    r.candidates(centres, &mut self.pairs);
                }
                self.pairs.sort_unstable();
                self.pairs.dedup();
            }
        }
        // Exact confirmation with rcssserver's strict test (parry and rapier count touching as overlap).
        let radii = &self.radii;
        self.pairs.retain(|&(i, j)| {
            let r = radii[i] + radii[j];
            centres[i].distance_squared(centres[j]) < r * r
        });
        &self.pairs
    }
}

/// First hit of the segment `p → q` (a circle of radius `radius` moving) with a goal post, as the
/// fraction `t ∈ [0, 1]` of the segment and the centre of that post. Only the post nearest to `p`
/// and the one nearest to `q` are tested, as in rcssserver. A start exactly on a post circle that
/// moves away from it is not a hit (the server ignores that tangent case).
pub fn sweep_posts(p: Vec2, q: Vec2, radius: f64) -> Option<(f64, Vec2)> {
    let reach = GOAL_POST_RADIUS + radius;
    // Fastest rejection, no square root: |x| and |y| are convex along a segment, so they peak at
    // an end. If both ends keep |x| (or |y|) short of the posts' line by more than `reach` plus a
    // margin far above rounding, no point of the segment is within `reach` of a post, and the
    // exact test below would also answer `None`. This covers almost every move on the pitch.
    let (far_x, far_y) = (POSTS[0].x - reach - 1e-6, POSTS[1].y - reach - 1e-6);
    if (p.x.abs() < far_x && q.x.abs() < far_x) || (p.y.abs() < far_y && q.y.abs() < far_y) {
        return None;
    }
    sweep_posts_exact(p, q, radius)
}

/// [`sweep_posts`] without its convexity fast path (kept separate so that a test can check that
/// the fast path never changes an answer).
fn sweep_posts_exact(p: Vec2, q: Vec2, radius: f64) -> Option<(f64, Vec2)> {
    let reach = GOAL_POST_RADIUS + radius;
    // Cheap rejection: both ends far from every post.
    let near = |v: Vec2| {
        v.x.abs() >= POSTS[0].x - reach - 1e-9 && (v.y.abs() - POSTS[1].y).abs() <= reach + 1e-9
    };
    let d = q - p;
    if !near(p) && !near(q) {
        // The segment can still cross a post region if it is long; bound by the segment length.
        let len = d.length();
        let close = |c: Vec2| {
            let t = ((c - p).dot(d) / d.length_squared().max(1e-300)).clamp(0.0, 1.0);
            (p + d * t).distance(c) <= reach
        };
        if len < 1e-12 || (!close(nearest_post(p)) && !close(nearest_post(q))) {
            return None;
        }
    }
    let shape = Ball::new(reach);
    let mut best: Option<(f64, Vec2)> = None;
    let cands = [nearest_post(p), nearest_post(q)];
    for (k, c) in cands.iter().enumerate() {
        if k == 1 && cands[1] == cands[0] {
            break;
        }
        let ray = Ray::new(to_vector(p - *c), to_vector(d));
        if let Some(t) = shape.cast_local_ray(&ray, 1.0, true) {
            if t <= 0.0 && (p - *c).dot(d) >= 0.0 {
                continue; // tangent start moving away
            }
            if best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, *c));
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Vec2Ext;

    fn random_centres(n: usize, seed: u64) -> Vec<Vec2> {
        let mut r = crate::seed::Seed(seed).stream(crate::seed::Stream::Env, 0);
        (0..n)
            .map(|_| Vec2::new(r.uniform(40.0, 44.0), r.uniform(-2.0, 2.0)))
            .collect()
    }

    #[test]
    fn backends_agree_on_overlaps() {
        for n in [2usize, 3, 9, 23] {
            let radii: Vec<f64> = (0..n).map(|i| if i == 0 { 0.085 } else { 0.3 }).collect();
            let mut a = CollisionWorld::new(CollisionBackend::Pairwise, &radii);
            let mut b = CollisionWorld::new(CollisionBackend::RapierPipeline, &radii);
            for s in 0..20 {
                let c = random_centres(n, s);
                let pa = a.overlapping_pairs(&c).to_vec();
                let pb = b.overlapping_pairs(&c).to_vec();
                assert_eq!(pa, pb, "n={n} seed={s}");
            }
        }
    }

    #[test]
    fn touching_is_not_overlapping() {
        let mut w = CollisionWorld::new(CollisionBackend::Pairwise, &[0.085, 0.3]);
        assert!(
            w.overlapping_pairs(&[Vec2::new(0.0, 0.0), Vec2::new(0.385, 0.0)])
                .is_empty()
        );
        assert_eq!(
            w.overlapping_pairs(&[Vec2::new(0.0, 0.0), Vec2::new(0.38, 0.0)]),
            &[(0, 1)]
        );
    }

    #[test]
    fn sweep_fast_path_never_changes_the_answer() {
        let mut r = crate::seed::Seed(17).stream(crate::seed::Stream::Env, 0);
        let mut fast_exits = 0;
        for k in 0..200_000 {
            let radius = if r.below(2) == 0 { 0.085 } else { 0.3 };
            let reach = GOAL_POST_RADIUS + radius;
            // ends anywhere, near the posts, or right at the fast path's thresholds
            let end = |r: &mut crate::seed::Rng| match k % 4 {
                0 => Vec2::new(r.uniform(-60.0, 60.0), r.uniform(-40.0, 40.0)),
                1 => Vec2::new(r.uniform(51.5, 53.5), r.uniform(-9.0, 9.0)),
                2 => Vec2::new(r.uniform(-53.0, -52.0), r.uniform(6.5, 7.6)),
                _ => Vec2::new(
                    POSTS[0].x - reach + r.uniform(-3e-6, 3e-6),
                    POSTS[1].y - reach + r.uniform(-3e-6, 3e-6),
                ),
            };
            let p = end(&mut r);
            let q = if r.below(2) == 0 {
                p + Vec2::polar(r.uniform(0.0, 3.2), r.uniform(-3.2, 3.2))
            } else {
                end(&mut r)
            };
            let exact = sweep_posts_exact(p, q, radius);
            assert_eq!(
                sweep_posts(p, q, radius),
                exact,
                "{p:?} -> {q:?}, r = {radius}"
            );
            fast_exits += usize::from(exact.is_none());
        }
        assert!(fast_exits > 1000);
    }

    #[test]
    fn sweep_hits_the_near_post_first() {
        let (t, c) = sweep_posts(Vec2::new(52.44, 5.0), Vec2::new(52.44, 9.0), 0.085).unwrap();
        assert_eq!(c, POSTS[1]);
        assert!((c.x - 52.44).abs() < 1e-12 && (c.y - 7.07).abs() < 1e-12);
        assert!((5.0 + 4.0 * t - (7.07 - 0.145)).abs() < 1e-9);
        assert!(sweep_posts(Vec2::new(30.0, 0.0), Vec2::new(31.0, 0.0), 0.3).is_none());
        // moving away from a touching start is not a hit
        assert!(
            sweep_posts(Vec2::new(52.44, 7.07 - 0.145), Vec2::new(52.44, 6.0), 0.085).is_none()
        );
    }
}
