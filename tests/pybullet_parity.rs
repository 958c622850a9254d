//! The rapier robots are PyBullet's robots: the facts PyBullet 3.2.7 reports (masses, inertias,
//! centres of mass, parts, limits, torques, friction) and its measured behaviour (zero torque,
//! uniform random actions, a replayed action file), read from fixtures that
//! `benches/pybullet/reference.py` wrote (`facts`, `rollouts`). No Python runs at test time.
//!
//! Regenerate the fixtures:
//!
//! ```text
//! python3 -m venv /tmp/pyb && /tmp/pyb/bin/pip install "pybullet==3.2.7" "gym==0.26.2" "numpy<2"
//! cd benches/pybullet && /tmp/pyb/bin/python reference.py facts && /tmp/pyb/bin/python reference.py rollouts
//! ```
//!
//! and the learned-gait fixture (SB3's Ant policy trained on PyBullet, `benches/learning_parity.sh
//! ant-placement sb3-pybullet 2 2`; the venv of `benches/pybullet/README.md`):
//!
//! ```text
//! cd benches/pybullet && ENGINES=pybullet python cross_eval.py ant 10 ../../tests/fixtures/pybullet_ant_gait.json \
//!     ../../data/parity_learning/ant_placement/sb3-pybullet-ant-s2.policy.pt
//! cd ../sb3 && python policy_to_adapref.py ../../data/parity_learning/ant_placement/sb3-pybullet-ant-s2.policy.pt \
//!     ../../data/parity_learning/ant_placement/adapref-ant-s0/policy.json ../../tests/fixtures/pybullet_ant_gait_policy.json
//! ```

use std::collections::BTreeMap;

use adapref::envs::robots::FLOOR_FRICTION;
use adapref::envs::{Env, EnvName, Sim, make, make_on, parse_actions, run_actions};
use serde_json::Value;

fn fixture(name: &str) -> Value {
    let path = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn facts(env: EnvName) -> Value {
    fixture(&format!("pybullet_{}.json", env.as_str()))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap_or_else(|| panic!("not an array: {v}")).iter().map(f).collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}

/// Every PyBullet link with mass appears, by name, with its mass and inertia diagonal (1e-4
/// relative), and the rapier bodies carry exactly those masses.
#[test]
fn masses_and_inertias_equal_pybullets_get_dynamics_info() {
    for env in EnvName::ALL {
        let facts = facts(env);
        let robot = env.robot();
        let ours: BTreeMap<&str, _> =
            robot.bodies.iter().flat_map(|b| &b.inertial).map(|l| (l.name, *l)).collect();
        let mut massive = 0;
        for link in facts["links"].as_array().unwrap() {
            let mass = f(&link["mass"]);
            if mass == 0.0 {
                continue;
            }
            massive += 1;
            let name = match link["link"].as_str().unwrap() {
                "base" => "torso",
                n => n,
            };
            let l = ours.get(name).unwrap_or_else(|| panic!("{env:?}: no link {name}"));
            assert!(rel(l.mass, mass) < 1e-4, "{env:?} {name}: mass {} vs {mass}", l.mass);
            for (a, b) in l.inertia.iter().zip(floats(&link["inertia_diagonal"])) {
                assert!(rel(*a, b) < 1e-4, "{env:?} {name}: inertia {:?} vs {b}", l.inertia);
            }
            assert_eq!(floats(&link["inertia_orientation"]), vec![0.0, 0.0, 0.0, 1.0], "{env:?} {name}");
        }
        assert_eq!(ours.len(), massive, "{env:?}: links with mass");
        let total = f(&facts["total_mass"]);
        assert!(rel(robot.total_mass(), total) < 1e-4, "{env:?}: {} vs {total}", robot.total_mass());
        let sim = make(env);
        let simulated: f64 = sim.mass_properties().iter().map(|m| m.0).sum();
        assert!(rel(simulated, total) < 1e-4, "{env:?}: rapier holds {simulated} kg, PyBullet {total}");
        // A body made of one link has that link's principal inertia.
        for ((body, mp), b) in robot.bodies.iter().zip(sim.mass_properties()).zip(0..) {
            if let [l] = body.inertial.as_slice() {
                let (mut a, mut e) = (mp.2, l.inertia);
                a.sort_by(f64::total_cmp);
                e.sort_by(f64::total_cmp);
                for (x, y) in a.iter().zip(e) {
                    assert!(rel(*x, y) < 1e-4, "{env:?} body {b}: inertia {a:?} vs {e:?}");
                }
            }
        }
    }
}

/// `robot.parts` (whose mean x gives the progress term) has PyBullet's entries at PyBullet's
/// positions with every joint at 0: each massive link's COM by name, all parts as a multiset.
#[test]
fn parts_and_centres_of_mass_sit_where_pybullets_do() {
    for env in EnvName::ALL {
        let facts = facts(env);
        let theirs = facts["parts_at_zero_angles"].as_array().unwrap();
        let mut sim = make(env);
        sim.reset_to(&vec![0.0; sim.spec().act_dim]);
        let parts = sim.robot().parts();
        let at = sim.part_positions();
        assert_eq!(parts.len(), theirs.len(), "{env:?}: number of parts");
        let near = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-4);
        for t in theirs {
            let name = t["name"].as_str().unwrap();
            let pos = floats(&t["position"]);
            if let Some(i) = parts.iter().position(|p| p.name == name) {
                assert!(near(&at[i], &pos), "{env:?} {name}: {:?} vs {pos:?}", at[i]);
            }
        }
        let key = |p: &[f64]| p.iter().map(|x| (x * 1e4).round() as i64).collect::<Vec<_>>();
        let mut a: Vec<_> = at.iter().map(|p| key(p)).collect();
        let mut b: Vec<_> = theirs.iter().map(|t| key(&floats(&t["position"]))).collect();
        a.sort();
        b.sort();
        assert_eq!(a, b, "{env:?}: part positions");
    }
}

#[test]
fn joint_limits_torques_and_friction_are_pybullets() {
    for env in EnvName::ALL {
        let facts = facts(env);
        let robot = env.robot();
        let joints = facts["joints"].as_array().unwrap();
        let hinges: Vec<_> = robot.hinges().map(|(_, h)| h.clone()).collect();
        assert_eq!(hinges.len(), joints.len(), "{env:?}");
        for (h, j) in hinges.iter().zip(joints) {
            assert_eq!(h.name, j["name"].as_str().unwrap(), "{env:?}: joint order");
            assert!((h.range[0] - f(&j["lower"])).abs() < 1e-6 && (h.range[1] - f(&j["upper"])).abs() < 1e-6);
            assert!(rel(h.max_torque, f(&j["max_torque"])) < 1e-9, "{env:?} {}", h.name);
        }
        let link_mu = facts["links"].as_array().unwrap().iter().find(|l| f(&l["mass"]) > 0.0).unwrap();
        assert!(rel(robot.friction, f(&link_mu["lateral_friction"])) < 1e-6, "{env:?}");
        assert!(rel(FLOOR_FRICTION, f(&facts["floor"]["lateral_friction"])) < 1e-6);
        assert_eq!(facts["friction_combine"], "multiply");
        let z0 = f(&facts["initial_torso_z"]);
        let mut sim = make(env);
        let obs = sim.reset(Some(0));
        assert_eq!(obs[0], 0.0);
        let z = robot.bodies[0].pos[2] + robot.bodies[0].inertial[0].com[2];
        assert!((z - z0).abs() < 1e-6, "{env:?}: torso starts at z {z}, PyBullet {z0}");
    }
}

/// Our side of every reference run, measured once per task for all the tests below.
fn parity(env: EnvName) -> &'static adapref::envs::parity::Parity {
    use std::sync::OnceLock;
    static CACHE: [OnceLock<adapref::envs::parity::Parity>; 3] =
        [OnceLock::new(), OnceLock::new(), OnceLock::new()];
    let i = EnvName::ALL.iter().position(|&e| e == env).unwrap();
    CACHE[i].get_or_init(|| {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
        let (reference, actions) = adapref::envs::parity::load_reference(&dir, env).unwrap();
        adapref::envs::parity::measure(env, Sim::default(), &reference, &actions)
    })
}

fn within(what: &str, env: EnvName, ours: f64, theirs: f64, tol: f64) {
    println!("{env:?} {what}: adapref {ours:.3}, PyBullet {theirs:.3} (ratio {:.3})", ours / theirs);
    assert!(
        rel(ours, theirs) <= tol,
        "{env:?} {what}: adapref {ours:.3} vs PyBullet {theirs:.3}, beyond {tol}"
    );
}

/// Zero torque, seeds 0–9: the same way of ending (the cheetah runs to the time limit, the Ant
/// and the Hopper fall and terminate), mean length and return within 15% of PyBullet's.
#[test]
fn zero_torque_outcome_matches_pybullet() {
    for env in EnvName::ALL {
        let p = parity(env);
        for (ours, theirs) in p.adapref.zero.iter().zip(&p.pybullet.zero) {
            let ends = |l: usize| l < 1000;
            assert_eq!(
                ends(ours.length),
                ends(theirs.length),
                "{env:?} seed {}: {} vs {}",
                ours.seed,
                ours.length,
                theirs.length
            );
        }
        let m = |r: &adapref::envs::parity::Reference, f: fn(&adapref::envs::parity::ZeroEpisode) -> f64| {
            mean(&r.zero.iter().map(f).collect::<Vec<_>>())
        };
        within(
            "zero-torque length",
            env,
            m(&p.adapref, |z| z.length as f64),
            m(&p.pybullet, |z| z.length as f64),
            0.15,
        );
        within("zero-torque return", env, m(&p.adapref, |z| z.ret), m(&p.pybullet, |z| z.ret), 0.15);
    }
}

/// Uniform random actions over ≥ 200 episodes (PyBullet's step count; ours then run ≥ 180, the
/// Ant's longer episodes giving fewer): mean episode length and return within 10% of PyBullet's.
/// The Ant's mean length (853 against 798 since its ankles lag as Bullet's do; 776 before) is
/// the closest this test can hold it: its episodes end at other times than PyBullet's
/// (BENCHMARKS, "What stays different").
#[test]
fn random_policy_episode_lengths_and_returns_match_pybullet() {
    for env in EnvName::ALL {
        let p = parity(env);
        assert!(p.pybullet.random.episode_lengths.len() >= 200, "{env:?}: reference too small");
        assert!(
            p.adapref.random.episode_lengths.len() >= 180,
            "{env:?}: {} episodes",
            p.adapref.random.episode_lengths.len()
        );
        within("random length", env, p.adapref.random.mean_length(), p.pybullet.random.mean_length(), 0.10);
        within("random return", env, p.adapref.random.mean_return(), p.pybullet.random.mean_return(), 0.10);
    }
}

/// The committed action file from PyBullet's own reset angles: the continuous observation
/// entries track PyBullet's step by step until contacts take over. Reached (max |Δobs|): Ant ≤ 0.009
/// over its first 5 steps, in the air (0.022 on the first model, `Sim::MotorOnlyAnkles`, whose
/// ankle motors pushed back on the legs with half their torque where Bullet's lagging axis pushes
/// with 1/√2 of it), ≤ 0.035 over the first 10 (its feet are in the air or resting); Hopper ≤ 0.08 until its foot
/// lands at step 4, cheetah ≤ 0.01 at step 1 and then up to 0.24 where its front foot, reset
/// outside its range, hits its stop (rapier's limit holds softly where Bullet's holds at 0
/// velocity). After a contact or a stop, velocities differ by up to 0.8 (×0.1 rad/s): rapier
/// detects contacts once per step and solves soft constraints, Bullet detects them every
/// substep. Contact flags agree on ≥ 70% of the first 50 steps.
#[test]
fn replayed_actions_track_pybullets_observations_from_its_reset_state() {
    let bounds: [(EnvName, usize, f64); 5] = [
        (EnvName::Ant, 5, 0.012),
        (EnvName::Ant, 10, 0.05),
        (EnvName::Hopper, 3, 0.1),
        (EnvName::HalfCheetah, 1, 0.01),
        (EnvName::HalfCheetah, 3, 0.3),
    ];
    for (env, steps, tol) in bounds {
        let p = parity(env);
        let err = p.replay_obs_error(steps);
        assert!(err[0] < 1e-6, "{env:?}: the reset state differs by {} (PyBullet's are f32)", err[0]);
        println!("{env:?}: max |obs diff| over steps 0..={steps}: {err:.3?}");
        assert!(err.iter().all(|&e| e <= tol), "{env:?}: {err:?} beyond {tol}");
    }
    for env in EnvName::ALL {
        let agree = parity(env).replay_contact_agreement(50);
        println!("{env:?}: contact flags agree on {:.1}% of the first 50 steps", 100.0 * agree);
        assert!(agree >= 0.7, "{env:?}: {agree}");
    }
}

#[test]
fn action_files_replay_and_bad_rows_are_named() {
    let acts = parse_actions("0.5,-0.5,1\n\n# comment\n0,0,0\n").unwrap();
    assert_eq!(acts.len(), 2);
    let r = run_actions(EnvName::Hopper, Sim::default(), &acts, 0).unwrap();
    assert_eq!(r.steps, 2);
    let e = parse_actions("0.5,x,1\n").unwrap_err().to_string();
    assert!(e.contains("row 1, column 2") && e.contains("\"x\""), "{e}");
    let e = run_actions(EnvName::Hopper, Sim::default(), &[vec![0.0; 3], vec![0.0; 2]], 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("row 2") && e.contains("expects 3"), "{e}");
    assert!(parse_actions("\n# nothing\n").is_err());
}

/// `adapref parity`'s outputs: the frame has a row per comparison, the table (markdown and its
/// HTML) and both image formats are written.
#[test]
fn parity_frame_table_and_figure_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = adapref::figures::Outputs {
        data_dir: dir.path().join("data"),
        figure_dir: dir.path().join("figures"),
    };
    let p = vec![parity(EnvName::Hopper).clone()];
    let report = adapref::figures::parity::write_parity(&out, &p).unwrap();
    assert_eq!(report.files.len(), 5, "{:?}", report.files);
    let html = std::fs::read_to_string(out.figure_dir.join("table_parity_pybullet.html")).unwrap();
    assert!(html.contains("<td>hopper</td><td>random: mean length</td>"), "{html}");
    let df = adapref::analysis::parity::parity_frame(&p);
    assert_eq!(df.height(), p[0].rows().len());
    let table = std::fs::read_to_string(out.figure_dir.join("table_parity_pybullet.md")).unwrap();
    assert!(table.contains("| hopper | random: mean length |"), "{table}");
    assert!(std::fs::read(out.figure_dir.join("parity_pybullet.png")).unwrap().starts_with(b"\x89PNG"));
}

/// A gait PPO learned on PyBullet's own Ant (SB3 2.3.2, 1M steps, seed 2: 3127 over 10
/// deterministic episodes there) keeps at least 45% of its return on our Ant (measured 51%:
/// 1611), while on the first model, whose ankles matched only Bullet's motor side, it kept less
/// than 40% (measured 30%: 934). Bullet's lagging ankles are what the gait rests on; a model
/// change that loses them fails here although the recorded random-action runs still replay.
#[test]
fn a_gait_learned_on_pybullet_keeps_half_its_return_on_our_ant() {
    let reference = fixture("pybullet_ant_gait.json");
    let row = &reference["rows"][0];
    assert_eq!(row["engine"], "pybullet");
    let theirs = f(&row["mean_return"]);
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pybullet_ant_gait_policy.json");
    let policy: adapref::ppo::ActorCritic =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mean_return = |sim: Sim| {
        let mut env = make_on(EnvName::Ant, sim);
        let returns: Vec<f64> = (0..10)
            .map(|k| {
                let mut obs = env.reset(Some(3000 + k));
                let mut ret = 0.0;
                loop {
                    let s = env.step(&policy.act_deterministic(&obs)).unwrap();
                    ret += s.reward;
                    obs = s.obs;
                    if s.terminated || s.truncated {
                        break ret;
                    }
                }
            })
            .collect();
        mean(&returns)
    };
    let (now, first) = (mean_return(Sim::default()), mean_return(Sim::MotorOnlyAnkles));
    println!(
        "PyBullet {theirs:.0}; ours {now:.0} ({:.2}), first model {first:.0} ({:.2})",
        now / theirs,
        first / theirs
    );
    assert!(now >= 0.45 * theirs, "the PyBullet gait keeps {now:.0} of {theirs:.0} on our Ant");
    assert!(first < 0.40 * theirs, "on the first model it keeps {first:.0} of {theirs:.0}");
}

/// The candidate cheetah model (`Sim::CheetahIterations8`: its joints solved with 8 iterations a
/// substep) was calibrated on one quantity, the random-action alive term per step, and holds it
/// within 0.03 of PyBullet's (−0.669; measured −0.682) where the current model misses it by more
/// than 0.1 (−0.552): its thighs and shins touch the floor about as often as PyBullet's. Its
/// other random-action and zero-torque returns stay within the suite's tolerances, and the Ant
/// and the Hopper are the current model's bit for bit.
#[test]
fn the_candidate_cheetah_model_touches_the_floor_as_often_as_pybullets() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let (reference, actions) = adapref::envs::parity::load_reference(&dir, EnvName::HalfCheetah).unwrap();
    let candidate =
        adapref::envs::parity::measure(EnvName::HalfCheetah, Sim::CheetahIterations8, &reference, &actions);
    let current = parity(EnvName::HalfCheetah);
    let pyb = reference.random.mean_terms.alive;
    let (new, old) = (candidate.adapref.random.mean_terms.alive, current.adapref.random.mean_terms.alive);
    println!("random-action alive per step: PyBullet {pyb:.3}, candidate {new:.3}, current {old:.3}");
    assert!((new - pyb).abs() < 0.03, "candidate alive {new:.3} against PyBullet's {pyb:.3}");
    assert!((old - pyb).abs() > 0.1, "current alive {old:.3} against PyBullet's {pyb:.3}");
    let r = &candidate.adapref.random;
    within(
        "candidate random return",
        EnvName::HalfCheetah,
        r.mean_return(),
        reference.random.mean_return(),
        0.10,
    );
    let zero = |z: &[adapref::envs::parity::ZeroEpisode]| mean(&z.iter().map(|z| z.ret).collect::<Vec<_>>());
    within(
        "candidate zero-torque return",
        EnvName::HalfCheetah,
        zero(&candidate.adapref.zero),
        zero(&reference.zero),
        0.15,
    );
    for env in [EnvName::Ant, EnvName::Hopper] {
        let (mut a, mut b) = (make_on(env, Sim::CheetahIterations8), make_on(env, Sim::BulletAnkles));
        let (oa, ob) = (a.reset(Some(7)), b.reset(Some(7)));
        assert_eq!(oa, ob);
        for t in 0..60 {
            let act: Vec<f64> =
                (0..a.spec().act_dim).map(|j| ((t * 7 + j * 3) % 11) as f64 / 5.0 - 1.0).collect();
            let (sa, sb) = (a.step(&act).unwrap(), b.step(&act).unwrap());
            assert_eq!(sa.obs, sb.obs, "{env:?} step {t}");
            if sa.terminated {
                break;
            }
        }
    }
}
