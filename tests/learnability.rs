//! Each environment can be learned: a short random search over linear policies on the true
//! reward beats the zero-torque and random-action baselines (the full runs, reported in
//! `data/learnability/`, come from `adapref learnability`). The search is deterministic.

use adapref::envs::{ArsConfig, EnvName, learnability};

#[test]
fn random_search_learns_the_hopper_beyond_both_baselines() {
    let r = learnability(EnvName::Hopper, ArsConfig { iterations: 40, ..ArsConfig::default() }, |_, _| {});
    println!(
        "hopper: learned {:.1}, zero {:.1}, random {:.1}",
        r.learned_return, r.zero_return, r.random_return
    );
    assert!(r.learned_return > r.zero_return.max(r.random_return) + 100.0, "{r:?}");
}

#[test]
fn random_search_learns_the_cheetah_beyond_both_baselines() {
    let r =
        learnability(EnvName::HalfCheetah, ArsConfig { iterations: 25, ..ArsConfig::default() }, |_, _| {});
    println!(
        "half-cheetah: learned {:.1}, zero {:.1}, random {:.1}",
        r.learned_return, r.zero_return, r.random_return
    );
    assert!(r.learned_return > r.zero_return.max(r.random_return) + 500.0, "{r:?}");
}

#[test]
fn random_search_is_deterministic_given_its_seed() {
    let config = ArsConfig { iterations: 3, seed: 4, ..ArsConfig::default() };
    let a = learnability(EnvName::Hopper, config, |_, _| {});
    let b = learnability(EnvName::Hopper, config, |_, _| {});
    assert_eq!(a, b);
}
