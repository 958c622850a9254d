//! τ solving over 1M pairs, one thread: `Exact` and `Newton{3}` / `Newton{5}` of the linear
//! form, the quadratic root, and a plain copy of the same arrays (the memory-bandwidth bound
//! of reading d and writing τ). Run: `cargo bench --bench tau_solver`.

use std::hint::black_box;

use adapref::loss::{AdaptiveConfig, AdaptiveLoss, Regularizer, TauSolver};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

const N: usize = 1 << 20;

/// Reward differences ~ N(0, 2²) from a fixed SplitMix64 stream (Box–Muller).
fn reward_diffs() -> Vec<f64> {
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut uniform = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..N)
        .map(|_| {
            let (u, v) = (uniform().max(1e-300), uniform());
            2.0 * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        })
        .collect()
}

fn loss(regularizer: Regularizer, solver: TauSolver) -> AdaptiveLoss {
    AdaptiveConfig::default().with_regularizer(regularizer).with_solver(solver).build().unwrap()
}

fn bench(c: &mut Criterion) {
    let d = reward_diffs();
    let mut tau = vec![0.0; N];
    let mut group = c.benchmark_group("tau_1M_pairs");
    group.throughput(Throughput::Elements(N as u64));
    group.bench_function("copy", |b| b.iter(|| tau.copy_from_slice(black_box(&d))));
    let cases = [
        ("linear_exact", loss(Regularizer::Linear, TauSolver::Exact)),
        ("linear_newton3", loss(Regularizer::Linear, TauSolver::Newton { iters: 3, tau_init: 1.0 })),
        ("linear_newton5", loss(Regularizer::Linear, TauSolver::Newton { iters: 5, tau_init: 1.0 })),
        ("quadratic_newton3", loss(Regularizer::Quadratic, TauSolver::Newton { iters: 3, tau_init: 1.0 })),
        ("quadratic_exact", loss(Regularizer::Quadratic, TauSolver::Exact)),
    ];
    for (name, l) in cases {
        group.bench_function(name, |b| b.iter(|| l.solve_batch(black_box(&d), &mut tau)));
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
