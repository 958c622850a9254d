//! Writes a still of each robot at reset and after 60 zero-torque steps to /tmp:
//! `cargo run --release --example stills`.
use adapref::envs::{Env, EnvName, make};
use adapref::figures::render_png;
fn main() {
    for name in EnvName::ALL {
        let mut env = make(name);
        env.reset(Some(0));
        render_png(&env, 0, format!("/tmp/still_{}_0.png", name.as_str()).as_ref()).unwrap();
        for _ in 0..60 {
            env.step(&vec![0.0; env.spec().act_dim]).unwrap();
        }
        render_png(&env, 60, format!("/tmp/still_{}_60.png", name.as_str()).as_ref()).unwrap();
    }
}
