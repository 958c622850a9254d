//! Environment steps per second, random actions, one core, auto-reset included (as a
//! gymnasium loop does); the Ant also on the first simulator model (`ant-motor-only-ankles`),
//! for the cost of Bullet's lagging ankles side by side, and the cheetah on the candidate model
//! (`half-cheetah-cheetah-iterations-8`), for the cost of its 8 solver iterations. Run:
//! `cargo bench --bench env_step`.

use std::hint::black_box;

use adapref::envs::{Env, EnvName, Sim, make_on};
use adapref::rng::Rng;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

const STEPS: usize = 2000;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("env_steps");
    group.throughput(Throughput::Elements(STEPS as u64));
    let runs = EnvName::ALL.map(|n| (n, Sim::default(), n.as_str().to_string()));
    let first = (EnvName::Ant, Sim::MotorOnlyAnkles, format!("ant-{}", Sim::MotorOnlyAnkles));
    let candidate =
        (EnvName::HalfCheetah, Sim::CheetahIterations8, format!("half-cheetah-{}", Sim::CheetahIterations8));
    for (name, sim, label) in runs.into_iter().chain([first, candidate]) {
        let mut env = make_on(name, sim);
        let mut rng = Rng::new(0);
        let n = env.spec().act_dim;
        env.reset(Some(0));
        let mut a = vec![0.0; n];
        group.bench_function(label, |b| {
            b.iter(|| {
                for _ in 0..STEPS {
                    a.iter_mut().for_each(|x| *x = rng.uniform_in(-1.0, 1.0));
                    let s = env.step(black_box(&a)).unwrap();
                    if s.terminated || s.truncated {
                        env.reset(None);
                    }
                }
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(4));
    targets = bench
}
criterion_main!(benches);
