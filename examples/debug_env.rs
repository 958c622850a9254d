//! Prints a zero-torque episode of one task: `cargo run --release --example debug_env -- ant 300`.
use adapref::envs::{Env, EnvName, make};
fn main() {
    let name = match std::env::args().nth(1).as_deref() {
        Some("ant") => EnvName::Ant,
        Some("hopper") => EnvName::Hopper,
        _ => EnvName::HalfCheetah,
    };
    let steps: usize = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(200);
    let mut e = make(name);
    e.reset(Some(0));
    println!("{} total mass {:.2} kg", name.as_str(), e.total_mass());
    for t in 0..steps {
        let s = e.step(&vec![0.0; e.spec().act_dim]).unwrap();
        if t % 20 == 0 || s.terminated || t + 1 == steps {
            let q: Vec<String> = e.joint_state().iter().map(|x| format!("{:.2}", x.0)).collect();
            println!(
                "t {t} z-z0 {:.3} pitch {:.3} reward {:.3} q {q:?} terminated {}",
                s.obs[0], s.obs[7], s.reward, s.terminated
            );
        }
        if s.terminated {
            break;
        }
    }
}
