//! A small dense MLP (ReLU hidden layers, linear output) with hand-written backward pass, Adam,
//! orthogonal initialisation and global-norm gradient clipping.
//!
//! # How it works
//! Weights are row-major `[out][in]`; a batch is row-major `[n][features]`. `forward` keeps every
//! layer's activations in a [`Cache`]; `backward` takes dLoss/dOutput and accumulates into a
//! [`Grads`] of the same shapes as the parameters. Matrix products go through
//! `matrixmultiply::sgemm` (single-threaded, so results are bit-identical run to run).
//! [`Mlp::input_grad`] (and [`Mlp::backward_full`]) carry the chain one layer further, to
//! dLoss/dInput: ∂Q/∂a for the off-policy actor updates and ∂ max_a Q / ∂s for saliency.
//!
//! # Why hand-written, for the off-policy learners too
//! Measured on this machine (process CPU time, back to back at load 6–7; `docs/learn_bench.md` has
//! the commands):
//! one SAC-sized update (batch 256, [256, 256] actor and twin critics) takes 10.3 ms of CPU here against
//! 13.9 ms on burn 0.22.1 (flex + autodiff), one MP-DQN update (batch 128, [256, 128, 64], 3 passes)
//! 3.8 ms against 7.7 ms; burn would add 141 crates (≈ 70 min to build under that load).

use serde::{Deserialize, Serialize};

use crate::seed::Rng;

/// One dense layer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Linear {
    /// Inputs.
    pub inp: usize,
    /// Outputs.
    pub out: usize,
    /// Weights `[out][inp]`.
    pub w: Vec<f32>,
    /// Biases `[out]`.
    pub b: Vec<f32>,
}

/// C[m×n] = alpha·A[m×k]·B[k×n] + beta·C, with explicit row/column strides.
#[expect(clippy::too_many_arguments, reason = "the sgemm signature")]
fn gemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    (rsa, csa): (isize, isize),
    b: &[f32],
    (rsb, csb): (isize, isize),
    beta: f32,
    c: &mut [f32],
) {
    if m == 0 || n == 0 {
        return;
    }
    // Bounds: every index the kernel touches lies inside the slices (checked by the callers'
    // shapes; asserted here in debug builds).
    debug_assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n);
    // SAFETY: a, b, c are valid for the given shapes and strides (row-major, checked above), and
    // c does not alias a or b (distinct borrows).
    unsafe {
        matrixmultiply::sgemm(
            m,
            k,
            n,
            1.0,
            a.as_ptr(),
            rsa,
            csa,
            b.as_ptr(),
            rsb,
            csb,
            beta,
            c.as_mut_ptr(),
            n as isize,
            1,
        );
    }
}

/// Dot product with 8 independent accumulators (vectorisable).
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f32 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    acc.iter().sum::<f32>() + tail
}

/// A standard normal draw (Box–Muller).
pub fn gaussian(rng: &mut Rng) -> f64 {
    let u1 = rng.next_f64().max(1e-300);
    let u2 = rng.next_f64();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// An `rows × cols` matrix with orthonormal rows (rows ≤ cols) or columns, times `gain`
/// (Saxe et al.; the PPO implementation-details initialisation).
pub fn orthogonal(rows: usize, cols: usize, gain: f64, rng: &mut Rng) -> Vec<f32> {
    let (r, c) = if rows <= cols {
        (rows, cols)
    } else {
        (cols, rows)
    };
    // r vectors of length c, Gram–Schmidt (twice for stability).
    let mut v: Vec<Vec<f64>> = (0..r)
        .map(|_| (0..c).map(|_| gaussian(rng)).collect())
        .collect();
    for i in 0..r {
        for _ in 0..2 {
            let (done, rest) = v.split_at_mut(i);
            let vi = &mut rest[0];
            for vj in done.iter() {
                let d: f64 = vi.iter().zip(vj.iter()).map(|(a, b)| a * b).sum();
                for (a, b) in vi.iter_mut().zip(vj.iter()) {
                    *a -= d * b;
                }
            }
        }
        let n: f64 = v[i].iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
        for x in &mut v[i] {
            *x /= n;
        }
    }
    let mut out = vec![0.0f32; rows * cols];
    for i in 0..rows {
        for j in 0..cols {
            let x = if rows <= cols { v[i][j] } else { v[j][i] };
            out[i * cols + j] = (gain * x) as f32;
        }
    }
    out
}

impl Linear {
    /// Orthogonal weights with `gain`, zero biases.
    pub fn new(inp: usize, out: usize, gain: f64, rng: &mut Rng) -> Linear {
        Linear {
            inp,
            out,
            w: orthogonal(out, inp, gain, rng),
            b: vec![0.0; out],
        }
    }
}

/// A ReLU MLP.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    /// Layers; ReLU after every one but the last.
    pub layers: Vec<Linear>,
}

/// Activations of one forward pass: `acts[0]` is the input, `acts[i+1]` layer i's output
/// (after ReLU for hidden layers).
#[derive(Clone, Debug, Default)]
pub struct Cache {
    /// Batch size.
    pub n: usize,
    /// Per-layer activations.
    pub acts: Vec<Vec<f32>>,
}

impl Cache {
    /// The network output `[n][out]`.
    pub fn output(&self) -> &[f32] {
        self.acts.last().map(|v| v.as_slice()).unwrap_or(&[])
    }
}

/// Gradients shaped as an [`Mlp`]'s parameters, flattened per layer as (w, b).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grads {
    /// (dW, db) per layer.
    pub layers: Vec<(Vec<f32>, Vec<f32>)>,
}

/// One parameter of an [`Mlp`] (or its entry in a [`Grads`]): entry `index` of layer `layer`'s
/// weights, or of its biases when `bias`. The gradient tests nudge one at a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamAt {
    /// Layer.
    pub layer: usize,
    /// A bias (else a weight).
    pub bias: bool,
    /// Index into the layer's weights `[out][inp]` or biases `[out]`.
    pub index: usize,
}

impl Grads {
    /// The entry of parameter `p`.
    pub fn at(&self, p: ParamAt) -> f32 {
        let (w, b) = &self.layers[p.layer];
        if p.bias { b[p.index] } else { w[p.index] }
    }

    /// Sum of squares of every entry.
    pub fn sq_norm(&self) -> f64 {
        let sq = |v: &[f32]| -> f64 {
            // f32 partial sums over chunks of 8, accumulated in f64.
            v.chunks(8)
                .map(|c| c.iter().map(|x| x * x).sum::<f32>() as f64)
                .sum()
        };
        self.layers.iter().map(|(w, b)| sq(w) + sq(b)).sum()
    }

    /// Multiplies every entry by `s`.
    pub fn scale(&mut self, s: f32) {
        for (w, b) in &mut self.layers {
            w.iter_mut().chain(b.iter_mut()).for_each(|x| *x *= s);
        }
    }

    /// Sets every entry to zero.
    pub fn zero(&mut self) {
        for (w, b) in &mut self.layers {
            w.fill(0.0);
            b.fill(0.0);
        }
    }
}

impl Mlp {
    /// `sizes = [in, h1, …, out]`; hidden layers with gain √2, the output layer with `out_gain`.
    pub fn new(sizes: &[usize], out_gain: f64, rng: &mut Rng) -> Mlp {
        let n = sizes.len() - 1;
        let layers = (0..n)
            .map(|i| {
                let g = if i + 1 == n {
                    out_gain
                } else {
                    std::f64::consts::SQRT_2
                };
                Linear::new(sizes[i], sizes[i + 1], g, rng)
            })
            .collect();
        Mlp { layers }
    }

    /// Input width.
    pub fn inp(&self) -> usize {
        self.layers[0].inp
    }

    /// Output width.
    pub fn out(&self) -> usize {
        self.layers.last().map(|l| l.out).unwrap_or(0)
    }

    /// Parameter `p`, to nudge.
    pub fn at_mut(&mut self, p: ParamAt) -> &mut f32 {
        let l = &mut self.layers[p.layer];
        if p.bias {
            &mut l.b[p.index]
        } else {
            &mut l.w[p.index]
        }
    }

    /// A copy with parameter `p` moved by `delta` (one side of a finite difference).
    pub fn nudged(&self, p: ParamAt, delta: f32) -> Mlp {
        let mut m = self.clone();
        *m.at_mut(p) += delta;
        m
    }

    /// The gradient tests' probes: the first, a middle and the last weight, then the first and
    /// the last bias, of every layer in order.
    pub fn probes(&self) -> Vec<ParamAt> {
        let mut v = Vec::with_capacity(5 * self.layers.len());
        for (layer, l) in self.layers.iter().enumerate() {
            let (nw, nb) = (l.w.len(), l.b.len());
            for (bias, index) in [
                (false, 0),
                (false, nw / 2),
                (false, nw - 1),
                (true, 0),
                (true, nb - 1),
            ] {
                v.push(ParamAt { layer, bias, index });
            }
        }
        v
    }

    /// Zero gradients of this network's shapes.
    pub fn zero_grads(&self) -> Grads {
        Grads {
            layers: self
                .layers
                .iter()
                .map(|l| (vec![0.0; l.w.len()], vec![0.0; l.b.len()]))
                .collect(),
        }
    }

    /// Forward pass of `n` rows of `x`, keeping activations in `cache`.
    pub fn forward(&self, x: &[f32], n: usize, cache: &mut Cache) {
        assert_eq!(x.len(), n * self.inp(), "input shape");
        cache.n = n;
        cache.acts.resize(self.layers.len() + 1, Vec::new());
        cache.acts[0].clear();
        cache.acts[0].extend_from_slice(x);
        let last = self.layers.len() - 1;
        for (i, l) in self.layers.iter().enumerate() {
            let (head, tail) = cache.acts.split_at_mut(i + 1);
            let inp = &head[i];
            let y = &mut tail[0];
            y.clear();
            for _ in 0..n {
                y.extend_from_slice(&l.b);
            }
            if n == 1 {
                // One row: dot products (no GEMM packing overhead when acting).
                for (yo, wrow) in y.iter_mut().zip(l.w.chunks_exact(l.inp)) {
                    *yo += dot(inp, wrow);
                }
                if i != last {
                    y.iter_mut().for_each(|v| *v = v.max(0.0));
                }
                continue;
            }
            // Y[n×out] += X[n×in] · Wᵀ[in×out]
            gemm(
                n,
                l.inp,
                l.out,
                inp,
                (l.inp as isize, 1),
                &l.w,
                (1, l.inp as isize),
                1.0,
                y,
            );
            if i != last {
                y.iter_mut().for_each(|v| *v = v.max(0.0));
            }
        }
    }

    /// Backward pass: `dy` = dLoss/dOutput `[n][out]`; gradients are added to `g`.
    pub fn backward(&self, cache: &Cache, dy: &[f32], g: &mut Grads) {
        self.backward_full(cache, dy, Some(g), None);
    }

    /// Backward pass to the input only: `dx` becomes dLoss/dInput `[n][in]` (the parameters'
    /// gradients are not formed). For ∂Q/∂a of the actor–critic updates (the action is part of
    /// the critic's input) and for saliency maps (|∂ max_a Q / ∂ input|).
    pub fn input_grad(&self, cache: &Cache, dy: &[f32], dx: &mut Vec<f32>) {
        self.backward_full(cache, dy, None, Some(dx));
    }

    /// The general backward pass: parameter gradients added to `g` when given, dLoss/dInput
    /// written to `dx_out` (`[n][in]`, overwritten) when given. The input gradient is the same
    /// chain as the hidden layers' (dX = dY · W), taken one layer further; it costs one more
    /// GEMM of the first layer's shape.
    pub fn backward_full(
        &self,
        cache: &Cache,
        dy: &[f32],
        mut g: Option<&mut Grads>,
        mut dx_out: Option<&mut Vec<f32>>,
    ) {
        let n = cache.n;
        assert_eq!(dy.len(), n * self.out(), "output-gradient shape");
        let mut d = dy.to_vec();
        let mut dx = Vec::new();
        for i in (0..self.layers.len()).rev() {
            let l = &self.layers[i];
            let inp = &cache.acts[i];
            if let Some(g) = g.as_deref_mut() {
                let (gw, gb) = &mut g.layers[i];
                // dW[out×in] += dYᵀ[out×n] · X[n×in]
                gemm(
                    l.out,
                    n,
                    l.inp,
                    &d,
                    (1, l.out as isize),
                    inp,
                    (l.inp as isize, 1),
                    1.0,
                    gw,
                );
                for r in 0..n {
                    for (o, gbo) in gb.iter_mut().enumerate() {
                        *gbo += d[r * l.out + o];
                    }
                }
            }
            // dX[n×in] = dY[n×out] · W[out×in] (overwriting `out`).
            let through = |out: &mut Vec<f32>| {
                out.clear();
                out.resize(n * l.inp, 0.0);
                gemm(
                    n,
                    l.out,
                    l.inp,
                    &d,
                    (l.out as isize, 1),
                    &l.w,
                    (l.inp as isize, 1),
                    0.0,
                    out,
                );
            };
            if i == 0 {
                // The input has no ReLU.
                if let Some(out) = dx_out.as_deref_mut() {
                    through(out);
                }
                break;
            }
            // Then through the ReLU of layer i−1.
            through(&mut dx);
            for (v, a) in dx.iter_mut().zip(inp.iter()) {
                if *a <= 0.0 {
                    *v = 0.0;
                }
            }
            std::mem::swap(&mut d, &mut dx);
        }
    }

    /// Adds `coef · 2w` (the gradient of `coef · Σ w²`, weights only) to `g`.
    pub fn add_l2(&self, coef: f32, g: &mut Grads) {
        if coef == 0.0 {
            return;
        }
        for (l, (gw, _)) in self.layers.iter().zip(g.layers.iter_mut()) {
            for (gv, w) in gw.iter_mut().zip(l.w.iter()) {
                *gv += 2.0 * coef * w;
            }
        }
    }

    /// Σ w² over the weights (not biases).
    pub fn l2(&self) -> f64 {
        self.layers
            .iter()
            .flat_map(|l| l.w.iter())
            .map(|&w| (w as f64) * (w as f64))
            .sum()
    }
}

/// Adam state for one [`Mlp`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    /// First moments.
    pub m: Grads,
    /// Second moments.
    pub v: Grads,
    /// Steps taken.
    pub t: u64,
    /// β1.
    pub beta1: f32,
    /// β2.
    pub beta2: f32,
    /// ε (1e-5 as in the PPO implementations).
    pub eps: f32,
}

impl Adam {
    /// Fresh state for `net`.
    pub fn new(net: &Mlp) -> Adam {
        Adam {
            m: net.zero_grads(),
            v: net.zero_grads(),
            t: 0,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-5,
        }
    }

    /// One step of learning rate `lr` along `g`.
    pub fn step(&mut self, net: &mut Mlp, g: &Grads, lr: f32) {
        self.t += 1;
        let bc1 = 1.0 - self.beta1.powi(self.t as i32);
        let bc2 = 1.0 - self.beta2.powi(self.t as i32);
        let (b1, b2, eps) = (self.beta1, self.beta2, self.eps);
        // Plain slice loops (one per tensor) so that the compiler vectorises them.
        let (step, inv_bc2) = (lr / bc1, 1.0 / bc2);
        let upd = |p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32]| {
            let n = p.len();
            let (g, m, v) = (&g[..n], &mut m[..n], &mut v[..n]);
            for i in 0..n {
                let gi = g[i];
                let mi = b1 * m[i] + (1.0 - b1) * gi;
                let vi = b2 * v[i] + (1.0 - b2) * gi * gi;
                m[i] = mi;
                v[i] = vi;
                p[i] -= step * mi / ((vi * inv_bc2).sqrt() + eps);
            }
        };
        for (li, l) in net.layers.iter_mut().enumerate() {
            let (gw, gb) = &g.layers[li];
            let (mw, mb) = &mut self.m.layers[li];
            let (vw, vb) = &mut self.v.layers[li];
            upd(&mut l.w, gw, mw, vw);
            upd(&mut l.b, gb, mb, vb);
        }
    }
}

/// Scales all gradients together so that their global L2 norm is at most `max_norm`; returns the
/// norm before clipping (PPO's global clipping, not per tensor).
pub fn clip_global_norm(grads: &mut [&mut Grads], max_norm: f64) -> f64 {
    let norm = grads.iter().map(|g| g.sq_norm()).sum::<f64>().sqrt();
    if max_norm > 0.0 && norm > max_norm {
        let s = (max_norm / (norm + 1e-6)) as f32;
        for g in grads.iter_mut() {
            g.scale(s);
        }
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Seed, Stream};

    #[test]
    fn backward_matches_finite_differences() {
        let mut rng = Seed(3).stream(Stream::Learner, 0);
        let net = Mlp::new(&[4, 6, 3], 1.0, &mut rng);
        let x: Vec<f32> = (0..8).map(|_| gaussian(&mut rng) as f32).collect();
        // loss = Σ out · c
        let c = [0.3f32, -1.2, 0.7];
        let loss = |net: &Mlp| {
            let mut cache = Cache::default();
            net.forward(&x, 2, &mut cache);
            cache
                .output()
                .chunks(3)
                .map(|r| {
                    r.iter()
                        .zip(c.iter())
                        .map(|(a, b)| (a * b) as f64)
                        .sum::<f64>()
                })
                .sum::<f64>()
        };
        let mut cache = Cache::default();
        net.forward(&x, 2, &mut cache);
        let dy: Vec<f32> = (0..2).flat_map(|_| c).collect();
        let mut g = net.zero_grads();
        net.backward(&cache, &dy, &mut g);
        for li in 0..2 {
            for k in [0usize, 3, 5] {
                let mut p = net.clone();
                p.layers[li].w[k] += 1e-2;
                let mut m = net.clone();
                m.layers[li].w[k] -= 1e-2;
                let fd = (loss(&p) - loss(&m)) / 2e-2;
                assert!(
                    (fd - g.layers[li].0[k] as f64).abs() < 1e-2,
                    "{fd} {:?}",
                    g.layers[li].0[k]
                );
            }
        }
    }

    #[test]
    fn input_gradient_matches_finite_differences() {
        let mut rng = Seed(4).stream(Stream::Learner, 0);
        let net = Mlp::new(&[5, 7, 6, 2], 1.0, &mut rng);
        let n = 3;
        let x: Vec<f32> = (0..n * 5).map(|_| gaussian(&mut rng) as f32).collect();
        let c = [0.8f32, -0.5];
        let loss = |x: &[f32]| {
            let mut cache = Cache::default();
            net.forward(x, n, &mut cache);
            cache
                .output()
                .chunks(2)
                .map(|r| (r[0] * c[0] + r[1] * c[1]) as f64)
                .sum::<f64>()
        };
        let mut cache = Cache::default();
        net.forward(&x, n, &mut cache);
        let dy: Vec<f32> = (0..n).flat_map(|_| c).collect();
        let mut dx = Vec::new();
        net.input_grad(&cache, &dy, &mut dx);
        assert_eq!(dx.len(), x.len());
        // Both at once give the same parameter gradients as `backward`.
        let (mut g1, mut g2) = (net.zero_grads(), net.zero_grads());
        net.backward(&cache, &dy, &mut g1);
        let mut dx2 = Vec::new();
        net.backward_full(&cache, &dy, Some(&mut g2), Some(&mut dx2));
        assert_eq!(g1, g2);
        assert_eq!(dx, dx2);
        for i in 0..x.len() {
            let (mut p, mut m) = (x.clone(), x.clone());
            p[i] += 1e-3;
            m[i] -= 1e-3;
            let fd = (loss(&p) - loss(&m)) / 2e-3;
            assert!(
                (fd - dx[i] as f64).abs() < 2e-3,
                "input {i}: fd {fd} vs {}",
                dx[i]
            );
        }
    }

    #[test]
    fn orthogonal_rows_are_orthonormal() {
        let mut rng = Seed(1).stream(Stream::Learner, 0);
        let w = orthogonal(3, 5, 1.0, &mut rng);
        for i in 0..3 {
            for j in 0..3 {
                let d: f32 = (0..5).map(|k| w[i * 5 + k] * w[j * 5 + k]).sum();
                assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-5);
            }
        }
    }
}
