//! Prints PyBullet's and our observations side by side for the first steps of the replayed
//! action file (from PyBullet's reset angles): `cargo run --release --example parity_trace -- ant 12`.
//! With a third argument `long`, replays the whole first episode here and prints torso z and
//! the joint angles every 10 steps (PyBullet's side: `benches/pybullet/trace.py`).

use adapref::envs::parity::{load_reference, measure};
use adapref::envs::{Env, EnvName, Sim, make_on};

fn main() {
    let mut args = std::env::args().skip(1);
    let env = match args.next().as_deref() {
        Some("ant") => EnvName::Ant,
        Some("hopper") => EnvName::Hopper,
        _ => EnvName::HalfCheetah,
    };
    let steps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let (reference, actions) = load_reference(std::path::Path::new("tests/fixtures"), env).expect("fixtures");
    if args.next().as_deref() == Some("long") {
        let mut e = make_on(env, Sim::default());
        e.reset_to(&reference.replay.reset_angles[0]);
        for (t, a) in actions.iter().enumerate().take(steps) {
            let s = e.step(a).unwrap();
            if t % 10 == 0 || s.terminated {
                let q: Vec<String> = e.joint_state().iter().map(|x| format!("{:6.3}", x.0)).collect();
                println!(
                    "{t:4} z {:6.3} pitch {:6.3} q {} {}",
                    s.obs[0],
                    s.obs[7],
                    q.join(" "),
                    if s.terminated { "END" } else { "" }
                );
            }
            if s.terminated || s.truncated {
                break;
            }
        }
        return;
    }
    let p = measure(env, Sim::default(), &reference, &actions);
    let (a, b) = (&p.pybullet.replay.first_observations, &p.adapref.replay.first_observations);
    for t in 0..=steps.min(a.len() - 1) {
        let f = |v: &[f64]| v.iter().map(|x| format!("{x:7.3}")).collect::<Vec<_>>().join("");
        println!("t={t:3} pyb {}", f(&a[t]));
        println!("      our {}", f(&b[t]));
    }
    println!("max |obs diff| per step (contacts excluded): {:.3?}", p.replay_obs_error(steps));
    println!("contact flags agreeing over the first 50 steps: {:.3}", p.replay_contact_agreement(50));
}
