//! A small fully connected network with a hand-written forward and backward pass, for the
//! 64-wide MLPs of PPO and the reward model, where burn's per-op overhead dominates.
//!
//! Layer `l`: `y = x W_l + b_l`, `tanh` after every layer but the last. The parameters are one
//! flat `Vec<f32>` (what Adam and gradient clipping see); each layer's `W_l` (`fan_in ×
//! fan_out`, input-major) and `b_l` are ndarray views into it ([`Mlp::weights`],
//! [`Mlp::bias`]). Batches go in and come out as `rows × dim` ndarray views. The three
//! products of a layer (forward, weight gradient, input gradient) are one register-blocked
//! kernel ([`super::kernels`]) whose sums run in a fixed order: deterministic, and the same
//! bits on every x86-64 SIMD level.

use ndarray::{Array1, Array2, ArrayView1, ArrayView2, ArrayViewMut2};
use ndarray_rand::RandomExt;
use ndarray_rand::rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::kernels::{gemm_acc, gemm_tn_acc, tanh_in_place, transpose};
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

/// Activations kept by [`Mlp::forward`] for [`Mlp::backward`], and the backward pass's scratch.
#[derive(Clone, Debug, Default)]
pub struct Cache {
    /// `acts[0]` is the input; `acts[l + 1]` the output of layer `l` (after tanh if hidden).
    acts: Vec<Vec<f32>>,
    dims: Vec<usize>,
    rows: usize,
}

impl Cache {
    /// The network's output for the cached batch (`rows × out`).
    pub fn output(&self) -> ArrayView2<'_, f32> {
        let out = *self.dims.last().expect("forward ran");
        ArrayView2::from_shape((self.rows, out), self.acts.last().expect("forward ran")).expect("rows × out")
    }

    /// The rows of the cached batch.
    pub fn rows(&self) -> usize {
        self.rows
    }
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
        let mut net = Mlp { layers, params: vec![0.0f32; n], activation: Activation::Tanh };
        let last = net.layers.len() - 1;
        for l in 0..net.layers.len() {
            let gain = if l == last { output_gain } else { hidden_gain };
            let s = net.layers[l];
            let q = orthogonal_matrix(s.fan_out, s.fan_in, rng);
            // q is fan_out × fan_in (PyTorch's weight layout); W is its transpose.
            net.weights_mut(l).assign(&q.t().mapv(|v| gain * v as f32));
        }
        net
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

    /// `W_l` (`fan_in × fan_out`), a view into the parameters.
    pub fn weights(&self, l: usize) -> ArrayView2<'_, f32> {
        let s = self.layers[l];
        ArrayView2::from_shape((s.fan_in, s.fan_out), &self.params[s.w..s.w + s.fan_in * s.fan_out])
            .expect("fan_in × fan_out")
    }

    /// `W_l`, mutably.
    pub fn weights_mut(&mut self, l: usize) -> ArrayViewMut2<'_, f32> {
        let s = self.layers[l];
        ArrayViewMut2::from_shape((s.fan_in, s.fan_out), &mut self.params[s.w..s.w + s.fan_in * s.fan_out])
            .expect("fan_in × fan_out")
    }

    /// `b_l`, a view into the parameters.
    pub fn bias(&self, l: usize) -> ArrayView1<'_, f32> {
        let s = self.layers[l];
        ArrayView1::from(&self.params[s.b..s.b + s.fan_out])
    }

    /// Weight `W[k, o]` of layer `l` (input k, output o).
    pub fn weight(&self, l: usize, k: usize, o: usize) -> f32 {
        self.weights(l)[[k, o]]
    }

    /// Forward pass of a `rows × input_dim` batch into `cache`.
    pub fn forward(&self, input: ArrayView2<'_, f32>, cache: &mut Cache) {
        assert_eq!(
            input.ncols(),
            self.input_dim(),
            "input has {} columns, the network takes {}",
            input.ncols(),
            self.input_dim()
        );
        let rows = input.nrows();
        cache.rows = rows;
        cache.dims.clear();
        cache.dims.push(self.input_dim());
        cache.dims.extend(self.layers.iter().map(|s| s.fan_out));
        cache.acts.resize(self.layers.len() + 1, vec![]);
        cache.acts[0].clear();
        match input.as_slice() {
            Some(x) => cache.acts[0].extend_from_slice(x),
            None => cache.acts[0].extend(input.iter()),
        }
        let last = self.layers.len() - 1;
        for (l, s) in self.layers.iter().enumerate() {
            let (before, after) = cache.acts.split_at_mut(l + 1);
            let (x, y) = (&before[l], &mut after[0]);
            y.clear();
            let b = &self.params[s.b..s.b + s.fan_out];
            for _ in 0..rows {
                y.extend_from_slice(b);
            }
            gemm_acc(rows, s.fan_in, s.fan_out, x, &self.params[s.w..s.b], y);
            if l != last {
                match self.activation {
                    Activation::Tanh => tanh_in_place(y),
                    Activation::Relu => y.iter_mut().for_each(|v| *v = v.max(0.0)),
                }
            }
        }
    }

    /// Adds to `grad` (same layout as `params`) the gradient of `Σ dout · output` for the
    /// batch in `cache`, where `dout` is `∂loss/∂output` (`rows × output_dim`).
    pub fn backward(&self, cache: &Cache, dout: ArrayView2<'_, f32>, grad: &mut [f32]) {
        assert_eq!(grad.len(), self.params.len());
        let rows = cache.rows;
        assert_eq!(dout.dim(), (rows, self.output_dim()), "dout is not rows × output_dim");
        let mut delta: Vec<f32> = match dout.as_slice() {
            Some(d) => d.to_vec(),
            None => dout.iter().copied().collect(),
        };
        let (mut wt, mut prev) = (vec![], vec![]);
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
            let (gw, gb) = grad[s.w..s.b + s.fan_out].split_at_mut(s.fan_in * s.fan_out);
            for di in delta.chunks_exact(s.fan_out) {
                gb.iter_mut().zip(di).for_each(|(g, &d)| *g += d);
            }
            // ∂W += Xᵀ Δ, summed over rows in order.
            gemm_tn_acc(s.fan_in, rows, s.fan_out, x, &delta, gw);
            if l > 0 {
                // ∂X = Δ Wᵀ.
                transpose(s.fan_in, s.fan_out, &self.params[s.w..s.b], &mut wt);
                prev.clear();
                prev.resize(rows * s.fan_in, 0.0);
                gemm_acc(rows, s.fan_out, s.fan_in, &delta, &wt, &mut prev);
                std::mem::swap(&mut delta, &mut prev);
            }
        }
    }
}

/// A `rows × cols` matrix with orthonormal rows (or columns, whichever are fewer), from
/// Gram–Schmidt on a standard Gaussian matrix (drawn by `ndarray-rand` from `rng`'s stream):
/// the distribution PyTorch's `orthogonal_` samples.
pub fn orthogonal_matrix(rows: usize, cols: usize, rng: &mut Rng) -> Array2<f64> {
    let (n, m) = if rows >= cols { (rows, cols) } else { (cols, rows) };
    // The m columns of g, made orthonormal in turn (two passes: classical Gram–Schmidt twice
    // is as accurate as Householder for these sizes).
    let mut g: Array2<f64> = Array2::random_using((n, m), StandardNormal, rng);
    let mut j = 0;
    while j < m {
        for _ in 0..2 {
            for i in 0..j {
                let p = g.column(j).dot(&g.column(i));
                let qi = g.column(i).to_owned();
                g.column_mut(j).scaled_add(-p, &qi);
            }
        }
        let norm = g.column(j).dot(&g.column(j)).sqrt();
        if norm > 1e-6 {
            g.column_mut(j).mapv_inplace(|v| v / norm);
            j += 1;
        } else {
            // Numerically dependent on the earlier columns (probability ~0): draw again.
            let fresh: Array1<f64> = Array1::random_using(n, StandardNormal, rng);
            g.column_mut(j).assign(&fresh);
        }
    }
    if rows >= cols { g } else { g.reversed_axes() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loss(net: &Mlp, x: &[f32], rows: usize, target: &[f32]) -> f64 {
        let mut c = Cache::default();
        net.forward(ArrayView2::from_shape((rows, net.input_dim()), x).unwrap(), &mut c);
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
        net.forward(ArrayView2::from_shape((rows, 5), &x).unwrap(), &mut c);
        let dout: Vec<f32> = c.output().iter().zip(&t).map(|(y, t)| y - t).collect();
        let mut g = vec![0.0; net.params.len()];
        net.backward(&c, ArrayView2::from_shape((rows, 3), &dout).unwrap(), &mut g);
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
