//! The rapier3d locomotion environments keep PyBullet's contract: spaces, determinism,
//! physical sanity, the reward terms, time-limit truncation, and loud errors on bad actions.

use adapref::envs::{
    CheckPolicy, Env, EnvError, EnvName, Locomotion, MAX_EPISODE_STEPS, Physics, Sim, make, run_policy,
};
use adapref::rng::Rng;

#[test]
fn observation_and_action_dimensions_are_pybullets() {
    for (name, obs, act) in [(EnvName::HalfCheetah, 26, 6), (EnvName::Ant, 28, 8), (EnvName::Hopper, 15, 3)] {
        let mut env = make(name);
        assert_eq!((env.spec().obs_dim, env.spec().act_dim), (obs, act), "{name:?}");
        assert_eq!((env.spec().act_low, env.spec().act_high, env.spec().obs_clip), (-1.0, 1.0, 5.0));
        let o = env.reset(Some(1));
        assert_eq!(o.len(), obs);
        assert_eq!(env.step(&vec![0.0; act]).unwrap().obs.len(), obs);
    }
}

#[test]
fn same_seed_and_actions_give_bit_identical_trajectories() {
    for name in EnvName::ALL {
        let run = || {
            let mut env = make(name);
            let mut rng = Rng::new(9);
            let mut trace = env.reset(Some(42));
            for _ in 0..300 {
                let a: Vec<f64> = (0..env.spec().act_dim).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
                let s = env.step(&a).unwrap();
                trace.extend(&s.obs);
                trace.push(s.reward);
                if s.terminated || s.truncated {
                    trace.extend(env.reset(None));
                }
            }
            trace.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        };
        assert_eq!(run(), run(), "{name:?}");
    }
    // A different seed gives a different start.
    let (mut a, mut b) = (make(EnvName::Hopper), make(EnvName::Hopper));
    assert_ne!(a.reset(Some(1)), b.reset(Some(2)));
}

#[test]
fn zero_torque_hopper_falls_and_terminates_in_its_first_episode() {
    let mut env = make(EnvName::Hopper);
    env.reset(Some(0));
    let steps = (1..=MAX_EPISODE_STEPS).find(|_| env.step(&[0.0; 3]).unwrap().terminated);
    let steps = steps.expect("the hopper falls");
    assert!(steps < 200, "terminated after {steps} steps");
}

/// PyBullet's Ant with zero torque: the reset leaves its ankles below their 30° stops, the
/// stops do not pull them in, the legs give way and the torso lands (z 0.25) at step 19–20.
#[test]
fn zero_torque_ant_falls_flat_and_ends_at_step_20_as_in_pybullet() {
    for seed in 0..5 {
        let mut env = make(EnvName::Ant);
        env.reset(Some(seed));
        let end = (1..=MAX_EPISODE_STEPS).find(|_| env.step(&[0.0; 8]).unwrap().terminated);
        assert!(matches!(end, Some(18..=22)), "seed {seed}: ended at {end:?}");
    }
}

#[test]
fn half_cheetah_never_terminates() {
    let r = run_policy(EnvName::HalfCheetah, Sim::default(), 3000, 0, CheckPolicy::Random);
    assert_eq!((r.terminated, r.truncated, r.episodes), (0, 3, 3));
    assert!(r.episode_lengths.iter().all(|&l| l == MAX_EPISODE_STEPS));
}

/// 100k random-action steps per task: every value finite, and no joint pushed further out of
/// its range than it was at reset (PyBullet's stops hold a joint where it is; see
/// `Locomotion::hold_limits`) by more than the overshoot of a joint driven into its stop: less
/// than 0.5 rad ever, and by more than 0.05 rad in less than `share` of joint-steps, counted
/// after the first 30 steps of an episode. Measured at the default physics: HalfCheetah 0.86% of
/// joint-steps beyond 0.05 rad (max 0.32 rad), Ant 0.001% (max 0.10), Hopper 0.21% (max 0.07);
/// with 8 substeps: 0.07%, 0%, 0%.
fn check_limits(physics: Physics, share_max: [f64; 3]) {
    for (name, share_max) in EnvName::ALL.into_iter().zip(share_max) {
        let mut env = Locomotion::with_physics(name.robot(), physics);
        let limits: Vec<[f64; 2]> = env.robot().hinges().map(|(_, h)| h.range).collect();
        let mut rng = Rng::new(3);
        env.reset(Some(3));
        let held = |env: &Locomotion| -> Vec<[f64; 2]> {
            env.joint_state().iter().zip(&limits).map(|((q, _), r)| [r[0].min(*q), r[1].max(*q)]).collect()
        };
        let mut start = held(&env);
        let mut worst = vec![0.0f64; limits.len()];
        let (mut counted, mut beyond) = (0usize, 0usize);
        for _ in 0..100_000 {
            let a: Vec<f64> = (0..env.spec().act_dim).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
            let s = env.step(&a).unwrap();
            assert!(s.obs.iter().all(|x| x.is_finite()) && s.reward.is_finite(), "{name:?}: {s:?}");
            if env.elapsed() > 30 {
                for (((q, qd), r), w) in env.joint_state().into_iter().zip(&start).zip(&mut worst) {
                    assert!(q.is_finite() && qd.is_finite());
                    let v = (r[0] - q).max(q - r[1]);
                    *w = w.max(v);
                    counted += 1;
                    beyond += usize::from(v > 0.05);
                }
            }
            if s.terminated || s.truncated {
                env.reset(None);
                start = held(&env);
            }
        }
        let share = beyond as f64 / counted as f64;
        println!(
            "{name:?}: worst joint-limit violation per joint {worst:.3?} rad; {:.3}% of joint-steps beyond 0.05 rad",
            100.0 * share
        );
        let max = worst.iter().cloned().fold(0.0, f64::max);
        assert!(max < 0.5, "{name:?}: a joint left its range by {max} rad");
        assert!(share < share_max, "{name:?}: {share} of joint-steps beyond 0.05 rad");
    }
}

#[test]
fn random_actions_keep_values_finite_and_joints_within_limits() {
    check_limits(Physics::default(), [0.03, 0.006, 0.004]);
}

#[test]
fn finer_substeps_hold_the_cheetahs_limits_tighter() {
    check_limits(Physics { substeps: 8, solver_iterations: 4, ..Physics::default() }, [0.006, 0.0005, 0.001]);
}

/// From a state where every joint sits mid-range (`reset_to`), one step of +1 on joint j moves
/// that joint further in the positive direction than a zero-torque step.
#[test]
fn positive_torque_accelerates_its_joint_positively() {
    for name in EnvName::ALL {
        let n = make(name).spec().act_dim;
        let mid: Vec<f64> =
            make(name).robot().hinges().map(|(_, h)| 0.5 * (h.range[0] + h.range[1])).collect();
        let angle_after = |j: Option<usize>| {
            let mut env = make(name);
            env.reset_to(&mid);
            let mut a = vec![0.0; n];
            if let Some(j) = j {
                a[j] = 1.0;
            }
            env.step(&a).unwrap();
            env.joint_state()
        };
        let base = angle_after(None);
        for j in 0..n {
            let pushed = angle_after(Some(j));
            assert!(
                pushed[j].0 > base[j].0 + 1e-3,
                "{name:?} joint {j}: angle {} vs {}",
                pushed[j].0,
                base[j].0
            );
        }
    }
}

/// Dragging every body at 2 m/s moves every part of `robot.parts` but the floor, which PyBullet
/// counts in the mean: progress is 2 · (n − 1) / n, less Bullet's damping over one step.
#[test]
fn progress_is_the_parts_mean_velocity_when_dragged() {
    for name in EnvName::ALL {
        let mut env = make(name);
        env.reset(Some(0));
        env.set_root_velocity_x(2.0);
        let n = env.robot().parts().len() as f64;
        let s = env.step(&vec![0.0; env.spec().act_dim]).unwrap();
        let expected = 2.0 * (n - 1.0) / n;
        assert!(
            (s.terms.progress - expected).abs() < 0.1,
            "{name:?}: progress {} vs {expected}",
            s.terms.progress
        );
    }
}

#[test]
fn electricity_cost_is_zero_at_zero_action() {
    for name in EnvName::ALL {
        let r = run_policy(name, Sim::default(), 500, 1, CheckPolicy::Zero);
        assert_eq!(r.reward_terms.electricity, 0.0, "{name:?}");
        let r = run_policy(name, Sim::default(), 500, 1, CheckPolicy::Random);
        assert!(r.reward_terms.electricity < 0.0, "{name:?}");
    }
}

#[test]
fn time_limit_truncates_and_does_not_terminate() {
    let mut env = make(EnvName::HalfCheetah);
    env.reset(Some(0));
    for t in 1..=MAX_EPISODE_STEPS {
        let s = env.step(&[0.0; 6]).unwrap();
        assert!(!s.terminated);
        assert_eq!(s.truncated, t == MAX_EPISODE_STEPS, "step {t}");
    }
    assert_eq!(env.step(&[0.0; 6]), Err(EnvError::EpisodeOver));
}

#[test]
fn wrong_length_or_nan_action_is_an_error_not_a_clamp() {
    let mut env = make(EnvName::Ant);
    env.reset(Some(0));
    let e = env.step(&[0.0; 7]).unwrap_err();
    assert_eq!(e, EnvError::ActionLength { env: "ant".into(), expected: 8, got: 7 });
    assert!(e.to_string().contains("7 entries") && e.to_string().contains("expects 8"));
    let mut a = vec![0.0; 8];
    a[3] = f64::NAN;
    assert!(matches!(env.step(&a), Err(EnvError::ActionNotFinite { index: 3, .. })));
    a[3] = f64::INFINITY;
    assert!(env.step(&a).is_err());
    // Large finite actions are PyBullet's: clipped for the torque.
    a[3] = 7.0;
    assert!(env.step(&a).is_ok());
}

/// PyBullet ends an episode whose state is not finite; so do we, with a flag, and the values
/// handed to the learner stay finite.
#[test]
fn a_non_finite_state_ends_the_episode_with_the_diverged_flag() {
    let mut env = make(EnvName::Hopper);
    env.reset(Some(0));
    let s = env.step(&[0.0; 3]).unwrap();
    assert!(!s.diverged);
    env.set_root_velocity_x(f64::NAN);
    let s = env.step(&[0.0; 3]).unwrap();
    assert!(s.diverged && s.terminated && !s.truncated, "{s:?}");
    assert!(s.obs.iter().all(|x| x.is_finite()) && s.reward.is_finite(), "{s:?}");
    assert_eq!(env.step(&[0.0; 3]), Err(EnvError::EpisodeOver));
}

/// Bullet's ankle lag turns one link about its hinge; a robot whose unnormalised axis carries
/// bodies below it is refused by name rather than simulated with its chain left behind.
#[test]
#[should_panic(expected = "aux_1 has an unnormalised axis and bodies below it")]
fn an_unnormalised_axis_above_other_bodies_is_refused() {
    let mut robot = EnvName::Ant.robot();
    let thigh = robot.bodies.iter_mut().find(|b| b.name == "aux_1").unwrap();
    thigh.hinge.as_mut().unwrap().axis_length_sq = 2.0;
    Locomotion::with_physics(robot, Physics::default());
}
