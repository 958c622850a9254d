//! A small fully connected network with a hand-written forward and backward pass, for the
//! 64-wide MLPs of PPO and the reward model, where burn's per-op overhead dominates.
//!
//! Layer `l`: `y = x W_l + b_l`, `tanh` after every layer but the last. Weights are stored
//! input-major (`w[k · out + o]`), so both the forward pass and the weight gradient are
//! `axpy` loops over a contiguous output row, which the compiler vectorises; the input gradient
//! uses an 8-accumulator dot product (fixed order: deterministic).

use serde::{Deserialize, Serialize};

use crate::rng::Rng;

/// One dense layer's parameters, as offsets into the network's flat parameter vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LayerShape {
    /// Inputs.
    pub fan_in: usize,
    /// Outputs.
    pub fan_out: usize,
    /// Offset of `W` (`fan_in × fan_out`, input-major) in the parameter vector.
    pub w: usize,
    /// Offset of `b` (`fan_out`).
    pub b: usize,
}

/// The hidden layers' nonlinearity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    /// `tanh` (PPO's actor and critic).
    #[default]
    Tanh,
    /// `max(0, x)` (the reward model).
    Relu,
}

/// An MLP `sizes[0] → sizes[1] → … → sizes[L]`, tanh (or ReLU) hidden layers, linear output.
/// Parameters live in one flat vector (what Adam and gradient clipping see).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    /// Layer shapes.
    pub layers: Vec<LayerShape>,
    /// All weights and biases.
    pub params: Vec<f32>,
    /// Hidden nonlinearity.
    #[serde(default)]
    pub activation: Activation,
}

/// Activations kept by [`Mlp::forward`] for [`Mlp::backward`].
#[derive(Clone, Debug, Default)]
pub struct Cache {
    /// `acts[0]` is the input; `acts[l + 1]` the output of layer `l` (after tanh if hidden).
    acts: Vec<Vec<f32>>,
    rows: usize,
}

impl Cache {
    /// The network's output for the cached batch (`rows × out`).
    pub fn output(&self) -> &[f32] {
        self.acts.last().expect("forward ran")
    }
}

#[inline]
fn axpy(y: &mut [f32], a: f32, x: &[f32]) {
    for (yi, &xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// Dot product with 8 partial sums in a fixed order.
#[inline]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for j in 0..8 {
            acc[j] += x[j] * y[j];
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

impl Mlp {
    /// A network of the given sizes with orthogonal weights (gain `hidden_gain` on hidden
    /// layers, `output_gain` on the last) and zero biases, as Stable-Baselines3 initialises.
    pub fn orthogonal(sizes: &[usize], hidden_gain: f32, output_gain: f32, rng: &mut Rng) -> Self {
        assert!(sizes.len() >= 2, "an MLP needs an input and an output size");
        let mut layers = vec![];
        let mut n = 0;
        for win in sizes.windows(2) {
            let (fan_in, fan_out) = (win[0], win[1]);
            layers.push(LayerShape { fan_in, fan_out, w: n, b: n + fan_in * fan_out });
            n += fan_in * fan_out + fan_out;
        }
        let mut params = vec![0.0f32; n];
        let last = layers.len() - 1;
        for (l, s) in layers.iter().enumerate() {
            let gain = if l == last { output_gain } else { hidden_gain };
            let q = orthogonal_matrix(s.fan_out, s.fan_in, rng);
            // q is fan_out × fan_in (PyTorch's weight layout); store input-major.
            for o in 0..s.fan_out {
                for k in 0..s.fan_in {
                    params[s.w + k * s.fan_out + o] = gain * q[o * s.fan_in + k] as f32;
                }
            }
        }
        Mlp { layers, params, activation: Activation::Tanh }
    }

    /// The same network with ReLU hidden layers.
    pub fn with_activation(self, activation: Activation) -> Self {
        Mlp { activation, ..self }
    }

    /// Input size.
    pub fn input_dim(&self) -> usize {
        self.layers[0].fan_in
    }

    /// Output size.
    pub fn output_dim(&self) -> usize {
        self.layers.last().expect("layers").fan_out
    }

    /// Weight `W[k, o]` of layer `l` (input k, output o).
    pub fn weight(&self, l: usize, k: usize, o: usize) -> f32 {
        let s = self.layers[l];
        self.params[s.w + k * s.fan_out + o]
    }

    /// Forward pass of `rows` inputs (`rows × input_dim`, row-major) into `cache`.
    pub fn forward(&self, input: &[f32], rows: usize, cache: &mut Cache) {
        assert_eq!(input.len(), rows * self.input_dim(), "input is not rows × input_dim");
        cache.rows = rows;
        cache.acts.resize(self.layers.len() + 1, vec![]);
        cache.acts[0].clear();
        cache.acts[0].extend_from_slice(input);
        let last = self.layers.len() - 1;
        for (l, s) in self.layers.iter().enumerate() {
            let (before, after) = cache.acts.split_at_mut(l + 1);
            let x = &before[l];
            let y = &mut after[0];
            y.clear();
            y.resize(rows * s.fan_out, 0.0);
            let w = &self.params[s.w..s.w + s.fan_in * s.fan_out];
            let b = &self.params[s.b..s.b + s.fan_out];
            for (yi, xi) in y.chunks_exact_mut(s.fan_out).zip(x.chunks_exact(s.fan_in)) {
                yi.copy_from_slice(b);
                for (k, &xk) in xi.iter().enumerate() {
                    axpy(yi, xk, &w[k * s.fan_out..(k + 1) * s.fan_out]);
                }
                if l != last {
                    match self.activation {
                        Activation::Tanh => yi.iter_mut().for_each(|v| *v = v.tanh()),
                        Activation::Relu => yi.iter_mut().for_each(|v| *v = v.max(0.0)),
                    }
                }
            }
        }
    }

    /// Adds to `grad` (same layout as `params`) the gradient of `Σ dout · output` for the
    /// batch in `cache`, where `dout` is `∂loss/∂output` (`rows × output_dim`).
    pub fn backward(&self, cache: &Cache, dout: &[f32], grad: &mut [f32]) {
        assert_eq!(grad.len(), self.params.len());
        let rows = cache.rows;
        let mut delta = dout.to_vec();
        let last = self.layers.len() - 1;
        for l in (0..self.layers.len()).rev() {
            let s = self.layers[l];
            if l != last {
                let y = &cache.acts[l + 1];
                match self.activation {
                    // Through tanh: δ ← δ ⊙ (1 - y²).
                    Activation::Tanh => delta.iter_mut().zip(y).for_each(|(d, &y)| *d *= 1.0 - y * y),
                    // Through ReLU: δ ← δ ⊙ [y > 0].
                    Activation::Relu => {
                        delta.iter_mut().zip(y).for_each(|(d, &y)| *d = if y > 0.0 { *d } else { 0.0 })
                    }
                }
            }
            let x = &cache.acts[l];
            {
                let (gw, gb) = grad[s.w..s.b + s.fan_out].split_at_mut(s.fan_in * s.fan_out);
                for (di, xi) in delta.chunks_exact(s.fan_out).zip(x.chunks_exact(s.fan_in)) {
                    axpy(gb, 1.0, di);
                    for (k, &xk) in xi.iter().enumerate() {
                        axpy(&mut gw[k * s.fan_out..(k + 1) * s.fan_out], xk, di);
                    }
                }
            }
            if l > 0 {
                let w = &self.params[s.w..s.w + s.fan_in * s.fan_out];
                let mut prev = vec![0.0f32; rows * s.fan_in];
                for (pi, di) in prev.chunks_exact_mut(s.fan_in).zip(delta.chunks_exact(s.fan_out)) {
                    for (k, p) in pi.iter_mut().enumerate() {
                        *p = dot(&w[k * s.fan_out..(k + 1) * s.fan_out], di);
                    }
                }
                delta = prev;
            }
        }
    }
}

/// A `rows × cols` matrix with orthonormal rows (or columns, whichever are fewer), from
/// Gram–Schmidt on a Gaussian matrix: the distribution PyTorch's `orthogonal_` samples.
pub fn orthogonal_matrix(rows: usize, cols: usize, rng: &mut Rng) -> Vec<f64> {
    let (n, m) = if rows >= cols { (rows, cols) } else { (cols, rows) };
    // m orthonormal vectors of length n.
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(m);
    while q.len() < m {
        let mut v: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        for _ in 0..2 {
            for u in &q {
                let p: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(u).for_each(|(a, b)| *a -= p * b);
            }
        }
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm > 1e-6 {
            q.push(v.into_iter().map(|a| a / norm).collect());
        }
    }
    let mut out = vec![0.0; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            out[r * cols + c] = if rows >= cols { q[c][r] } else { q[r][c] };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loss(net: &Mlp, x: &[f32], rows: usize, target: &[f32]) -> f64 {
        let mut c = Cache::default();
        net.forward(x, rows, &mut c);
        c.output().iter().zip(target).map(|(y, t)| 0.5 * ((y - t) as f64).powi(2)).sum()
    }

    #[test]
    fn backward_matches_finite_differences() {
        for act in [Activation::Tanh, Activation::Relu] {
            check_gradient(act);
        }
    }

    fn check_gradient(act: Activation) {
        let mut rng = Rng::new(1);
        let mut net = Mlp::orthogonal(&[5, 7, 6, 3], 2f32.sqrt(), 1.0, &mut rng).with_activation(act);
        net.params.iter_mut().for_each(|p| *p += 0.05 * rng.normal() as f32);
        let rows = 4;
        let x: Vec<f32> = (0..rows * 5).map(|_| rng.normal() as f32).collect();
        let t: Vec<f32> = (0..rows * 3).map(|_| rng.normal() as f32).collect();
        let mut c = Cache::default();
        net.forward(&x, rows, &mut c);
        let dout: Vec<f32> = c.output().iter().zip(&t).map(|(y, t)| y - t).collect();
        let mut g = vec![0.0; net.params.len()];
        net.backward(&c, &dout, &mut g);
        for i in (0..net.params.len()).step_by(3) {
            let h = if act == Activation::Relu { 1e-3f32 } else { 1e-2 };
            let mut p = net.clone();
            p.params[i] += h;
            let up = loss(&p, &x, rows, &t);
            p.params[i] -= 2.0 * h;
            let down = loss(&p, &x, rows, &t);
            let num = (up - down) / (2.0 * h as f64);
            assert!(
                (g[i] as f64 - num).abs() < 2e-3 * (1.0 + num.abs()),
                "{act:?} param {i}: {} vs {num}",
                g[i]
            );
        }
    }

    #[test]
    fn orthogonal_init_has_orthonormal_rows_times_gain() {
        let mut rng = Rng::new(2);
        let net = Mlp::orthogonal(&[26, 64, 6], 2f32.sqrt(), 0.01, &mut rng);
        // Hidden layer: W is 26 × 64 input-major, i.e. the 64 × 26 PyTorch matrix has
        // orthonormal columns: WᵀW... here Σ_o W[k,o] W[j,o] = gain² δ_kj.
        for k in 0..26 {
            for j in 0..26 {
                let s: f32 = (0..64).map(|o| net.weight(0, k, o) * net.weight(0, j, o)).sum();
                let want = if k == j { 2.0 } else { 0.0 };
                assert!((s - want).abs() < 1e-4, "({k},{j}): {s}");
            }
        }
        // Output layer 64 → 6: the 6 × 64 matrix has orthonormal rows, scaled by 0.01.
        for o in 0..6 {
            for p in 0..6 {
                let s: f32 = (0..64).map(|k| net.weight(1, k, o) * net.weight(1, k, p)).sum();
                let want = if o == p { 1e-4 } else { 0.0 };
                assert!((s - want).abs() < 1e-7, "({o},{p}): {s}");
            }
        }
        assert!(net.params[net.layers[0].b..net.layers[0].b + 64].iter().all(|&b| b == 0.0));
    }
}
