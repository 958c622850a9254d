//! What one between-method comparison of a paper table costs: the exact label-permutation test of
//! the paper's statistic over 10 + 10 seeds × 300 evaluation times (all 184,756 splits) with its
//! inverted interval ([`adapref::stats::compare`]), against the percentile bootstrap it replaced
//! (10,000 two-sample resamples, [`adapref::stats::difference_ci`]), side by side.
//! Run: `cargo bench --bench verdicts`.

use std::hint::black_box;

use adapref::rng::Rng;
use adapref::stats::{Claim, compare, difference_ci, mean};
use criterion::{Criterion, criterion_group, criterion_main};

/// 10 seeds of 300 evaluations: a rising curve, a seed effect and noise.
fn seeds(rng: &mut Rng, shift: f64) -> Vec<Vec<f64>> {
    (0..10)
        .map(|_| {
            let b = 300.0 * rng.normal();
            (0..300)
                .map(|t| 2500.0 * (1.0 - (-(t as f64) / 60.0).exp()) + b + 150.0 * rng.normal() + shift)
                .collect()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut rng = Rng::new(1);
    let (x, y) = (seeds(&mut rng, 100.0), seeds(&mut rng, 0.0));
    let (rx, ry): (Vec<&[f64]>, Vec<&[f64]>) =
        (x.iter().map(Vec::as_slice).collect(), y.iter().map(Vec::as_slice).collect());
    let max_mean = |g: &[Vec<f64>]| -> f64 {
        (0..300).map(|t| mean(&g.iter().map(|c| c[t]).collect::<Vec<_>>())).fold(f64::MIN, f64::max)
    };
    let mut group = c.benchmark_group("paper_statistic_10_vs_10_seeds_300_times");
    group.bench_function("permutation_exact_with_interval_and_paired", |b| {
        b.iter(|| compare(black_box(&rx), black_box(&ry), Claim::gain(150.0), true, 1))
    });
    group.bench_function("percentile_bootstrap_10000", |b| {
        b.iter(|| difference_ci(black_box(&x), black_box(&y), max_mean, 10_000, 0.95, 1))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
