//! The MLP's kernels at PPO's sizes, side by side in one run: our register-blocked product
//! against ndarray's `dot` (matrixmultiply), our vectorised `tanh` against libm's, and one
//! PPO minibatch (forward and backward of the 64-64 actor and critic, batch 64).
//! Run: `cargo bench --bench mlp`.

use std::hint::black_box;

use adapref::nn::kernels::{gemm_acc, tanh_in_place};
use adapref::nn::{Cache, Mlp};
use adapref::rng::Rng;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ndarray::Array2;

fn bench(c: &mut Criterion) {
    let mut rng = Rng::new(0);
    let mut g = c.benchmark_group("mlp");
    for &(m, k, n) in &[(64usize, 64usize, 64usize), (64, 26, 64)] {
        let a: Vec<f32> = (0..m * k).map(|_| rng.normal() as f32).collect();
        let b: Vec<f32> = (0..k * n).map(|_| rng.normal() as f32).collect();
        let mut cbuf = vec![0.0f32; m * n];
        g.throughput(Throughput::Elements((m * k * n) as u64));
        g.bench_function(format!("gemm_acc {m}x{k}x{n}"), |bch| {
            bch.iter(|| gemm_acc(m, k, n, black_box(&a), black_box(&b), &mut cbuf))
        });
        let (aa, bb) = (
            Array2::from_shape_vec((m, k), a.clone()).unwrap(),
            Array2::from_shape_vec((k, n), b.clone()).unwrap(),
        );
        let mut cc = Array2::<f32>::zeros((m, n));
        g.bench_function(format!("ndarray general_mat_mul {m}x{k}x{n}"), |bch| {
            bch.iter(|| ndarray::linalg::general_mat_mul(1.0, black_box(&aa), black_box(&bb), 1.0, &mut cc))
        });
    }
    let xs: Vec<f32> = (0..4096).map(|_| (rng.normal() * 2.0) as f32).collect();
    g.throughput(Throughput::Elements(xs.len() as u64));
    let mut buf = xs.clone();
    g.bench_function("tanh adapref 4096", |bch| {
        bch.iter(|| {
            buf.copy_from_slice(&xs);
            tanh_in_place(black_box(&mut buf));
        })
    });
    g.bench_function("tanh libm 4096", |bch| {
        bch.iter(|| {
            buf.copy_from_slice(&xs);
            black_box(&mut buf).iter_mut().for_each(|v| *v = v.tanh());
        })
    });
    let net = Mlp::orthogonal(&[26, 64, 64, 6], 2f32.sqrt(), 0.01, &mut rng);
    let x = Array2::from_shape_fn((64, 26), |_| rng.normal() as f32);
    let dout = Array2::from_shape_fn((64, 6), |_| rng.normal() as f32);
    let mut cache = Cache::default();
    let mut grad = vec![0.0f32; net.params.len()];
    g.throughput(Throughput::Elements(64));
    g.bench_function("actor forward+backward, batch 64", |bch| {
        bch.iter(|| {
            net.forward(black_box(x.view()), &mut cache);
            net.backward(&cache, dout.view(), &mut grad);
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
