//! The hand-written MLP gives the same outputs and gradients as burn's autodiff on the same
//! weights (an MLP 26 → 64 → 64 → 6 with tanh hidden layers, squared-error loss), for a
//! single row, a small batch and PPO's batch of 64 (which take different kernel paths).

use adapref::loss::to_host;
use adapref::nn::{Cache, Mlp};
use adapref::rng::Rng;
use burn::tensor::{Device, Tensor, TensorData};
use ndarray::ArrayView2;

fn tensor2(values: Vec<f64>, shape: [usize; 2], device: &Device) -> Tensor<2> {
    let like = Tensor::<1>::zeros([1], device);
    Tensor::from_data(TensorData::new(values, shape), (&like.device(), like.dtype()))
}

#[test]
fn mlp_forward_and_backward_equal_burn_autodiff() {
    for rows in [1, 13, 64] {
        check(rows);
    }
}

fn check(rows: usize) {
    let mut rng = Rng::new(7 + rows as u64);
    let sizes = [26, 64, 64, 6];
    let mut net = Mlp::orthogonal(&sizes, 2f32.sqrt(), 0.5, &mut rng);
    net.params.iter_mut().for_each(|p| *p += 0.02 * rng.normal() as f32);
    let x: Vec<f32> = (0..rows * 26).map(|_| rng.normal() as f32).collect();
    let target: Vec<f32> = (0..rows * 6).map(|_| rng.normal() as f32).collect();

    // Hand-written: loss = ½ Σ (y - t)².
    let mut cache = Cache::default();
    net.forward(ArrayView2::from_shape((rows, 26), &x).unwrap(), &mut cache);
    let y: Vec<f32> = cache.output().iter().copied().collect();
    let dout: Vec<f32> = y.iter().zip(&target).map(|(a, b)| a - b).collect();
    let mut grad = vec![0.0; net.params.len()];
    net.backward(&cache, ArrayView2::from_shape((rows, 6), &dout).unwrap(), &mut grad);

    // burn: the same weights as leaf tensors.
    let device = Device::flex().autodiff();
    let f64s = |v: &[f32]| v.iter().map(|&a| a as f64).collect::<Vec<_>>();
    let mut h = tensor2(f64s(&x), [rows, 26], &device);
    let mut leaves = vec![];
    for (l, s) in net.layers.iter().enumerate() {
        let w = tensor2(f64s(&net.params[s.w..s.w + s.fan_in * s.fan_out]), [s.fan_in, s.fan_out], &device)
            .require_grad();
        let b = tensor2(f64s(&net.params[s.b..s.b + s.fan_out]), [1, s.fan_out], &device).require_grad();
        h = h.matmul(w.clone()).add(b.clone());
        if l + 1 < net.layers.len() {
            h = h.tanh();
        }
        leaves.push((w, b));
    }
    let t = tensor2(f64s(&target), [rows, 6], &device);
    let diff = h.clone().sub(t);
    let loss = diff.clone().mul(diff).sum().mul_scalar(0.5);
    let grads = loss.backward();

    let burn_y = to_host(&h.reshape([rows * 6]));
    for (a, b) in y.iter().zip(&burn_y) {
        assert!((*a as f64 - b).abs() < 1e-5, "output {a} vs burn {b}");
    }
    for ((w, b), s) in leaves.iter().zip(&net.layers) {
        let gw = to_host(&w.grad(&grads).unwrap().reshape([s.fan_in * s.fan_out]));
        let gb = to_host(&b.grad(&grads).unwrap().reshape([s.fan_out]));
        for (i, g) in gw.iter().enumerate() {
            let mine = grad[s.w + i] as f64;
            assert!((mine - g).abs() < 1e-4 * (1.0 + g.abs()), "dW[{i}]: {mine} vs burn {g}");
        }
        for (i, g) in gb.iter().enumerate() {
            let mine = grad[s.b + i] as f64;
            assert!((mine - g).abs() < 1e-4 * (1.0 + g.abs()), "db[{i}]: {mine} vs burn {g}");
        }
    }
}
