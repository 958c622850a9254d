//! PyBullet's `WalkerBase` logic on a rapier3d world: reset, torque control, the observation
//! (`calc_state`), the reward terms and the alive/termination rules (SPEC §2).

use std::f64::consts::PI;

use rapier3d::prelude::*;

use super::robots::{AliveRule, Robot, Root, Shape};
use super::{DT, Env, EnvError, EnvSpec, MAX_EPISODE_STEPS, OBS_CLIP, RewardTerms, Step};
use crate::rng::Rng;

/// Gravity, m/s² (PyBullet's stadium scene).
const GRAVITY: f32 = 9.8;
/// How finely rapier integrates one env step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Physics {
    /// Substeps per env step (rapier's `num_solver_iterations`). Default 4: PyBullet's 4
    /// substeps of 0.0165/4 s.
    pub substeps: usize,
    /// Constraint-solver iterations inside each substep (rapier's
    /// `num_internal_pgs_iterations`). Default 4: with rapier's default of 1 the Ant's loaded
    /// ankles drift up to 1 rad past their limits (impulse joints converge slowly on its heavy
    /// chains).
    pub solver_iterations: usize,
}

impl Default for Physics {
    fn default() -> Self {
        Physics { substeps: 4, solver_iterations: 4 }
    }
}
/// Distance of the walk target along x, m.
const TARGET_X: f64 = 1000.0;
/// Collision group of the floor.
const FLOOR: Group = Group::GROUP_1;
/// Collision group of robot parts: they touch the floor, never each other.
const PARTS: Group = Group::GROUP_2;

fn v3(a: [f64; 3]) -> Vector {
    Vector::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

/// One actuated hinge in the world.
#[derive(Clone, Debug)]
struct Actuator {
    joint: ImpulseJointHandle,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    /// Axis in the parent's frame.
    axis: Vector,
    lo: f64,
    hi: f64,
    max_torque: f64,
}

/// Positions of a robot's shapes at one instant, for drawing.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Capsules as `(a, b, radius)` and spheres as `(c, c, radius)`, world coordinates.
    pub segments: Vec<([f64; 3], [f64; 3], f64)>,
}

/// A PyBullet locomotion task simulated by rapier3d.
///
/// One env step is one rapier step of `dt = 0.0165 s` split into [`Physics::substeps`],
/// impulse hinges with limits, torques applied as equal and opposite pairs on the
/// two bodies of each hinge, and a half-space floor.
pub struct Locomotion {
    robot: Robot,
    physics: Physics,
    spec: EnvSpec,
    world: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    colliders: Vec<Vec<ColliderHandle>>,
    actuators: Vec<Actuator>,
    rng: Rng,
    elapsed: usize,
    over: bool,
    initial_z: f64,
    potential: f64,
    feet_contact: Vec<f64>,
}

impl Locomotion {
    /// An environment for `robot` with the default [`Physics`], seeded with 0 until the first
    /// `reset(Some(seed))`.
    pub fn new(robot: Robot) -> Self {
        Self::with_physics(robot, Physics::default())
    }

    /// An environment for `robot` integrated with `physics`.
    pub fn with_physics(robot: Robot, physics: Physics) -> Self {
        let spec = EnvSpec {
            name: robot.name.to_string(),
            obs_dim: robot.obs_dim(),
            act_dim: robot.act_dim(),
            act_low: -1.0,
            act_high: 1.0,
            obs_clip: OBS_CLIP,
            max_episode_steps: MAX_EPISODE_STEPS,
        };
        let feet = robot.feet.len();
        let mut env = Locomotion {
            robot,
            physics,
            spec,
            world: PhysicsWorld::new(),
            bodies: vec![],
            colliders: vec![],
            actuators: vec![],
            rng: Rng::new(0),
            elapsed: 0,
            over: true,
            initial_z: 0.0,
            potential: 0.0,
            feet_contact: vec![0.0; feet],
        };
        env.build(&vec![0.0; env.spec.act_dim]);
        env
    }

    /// The robot definition.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Steps taken in the current episode.
    pub fn elapsed(&self) -> usize {
        self.elapsed
    }

    /// Builds a fresh world with the joints at angles `q` (forward kinematics), at rest.
    fn build(&mut self, q: &[f64]) {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -GRAVITY);
        world.integration_parameters.dt = DT as f32;
        world.integration_parameters.num_solver_iterations = self.physics.substeps.max(1);
        world.integration_parameters.num_internal_pgs_iterations = self.physics.solver_iterations.max(1);
        let friction = self.robot.friction as f32;
        let floor = world.insert_body(RigidBodyBuilder::fixed());
        world.insert_collider(
            ColliderBuilder::halfspace(rapier3d::na::Unit::new_unchecked(Vector::Z))
                .friction(friction)
                .collision_groups(InteractionGroups::new(FLOOR, PARTS, InteractionTestMode::And)),
            Some(floor),
        );
        let mut poses: Vec<Pose> = Vec::with_capacity(self.robot.bodies.len());
        let mut bodies = Vec::with_capacity(self.robot.bodies.len());
        let mut colliders = Vec::with_capacity(self.robot.bodies.len());
        let mut actuators = Vec::new();
        let mut qi = q.iter();
        for body in &self.robot.bodies {
            let pose = match (body.parent, &body.hinge) {
                (Some(p), Some(h)) => {
                    let angle = *qi.next().expect("one angle per hinge") as f32;
                    poses[p]
                        * Pose::from_translation(v3(body.pos))
                        * Pose::from_rotation(Rotation::from_axis_angle(v3(h.axis), angle))
                }
                (Some(p), None) => poses[p] * Pose::from_translation(v3(body.pos)),
                (None, _) => Pose::from_translation(v3(body.pos)),
            };
            poses.push(pose);
            let mut rb = RigidBodyBuilder::dynamic().pose(pose).can_sleep(false);
            if self.robot.root == Root::Planar && body.parent.is_none() {
                rb = rb.enabled_translations(true, false, true).enabled_rotations(false, true, false);
            }
            let handle = world.insert_body(rb);
            let mut hs = Vec::with_capacity(body.shapes.len());
            for shape in &body.shapes {
                let builder = match *shape {
                    Shape::Capsule { a, b, radius } => {
                        ColliderBuilder::capsule_from_endpoints(v3(a), v3(b), radius as f32)
                    }
                    Shape::Sphere { center, radius } => {
                        ColliderBuilder::ball(radius as f32).translation(v3(center))
                    }
                };
                let builder = match body.mass {
                    Some(m) => builder.mass((m / body.shapes.len() as f64) as f32),
                    None => builder.density(1000.0),
                };
                hs.push(world.insert_collider(
                    builder.friction(friction).collision_groups(InteractionGroups::new(
                        PARTS,
                        FLOOR,
                        InteractionTestMode::And,
                    )),
                    Some(handle),
                ));
            }
            if let (Some(p), Some(h)) = (body.parent, &body.hinge) {
                let joint = RevoluteJointBuilder::new(v3(h.axis))
                    .local_anchor1(v3(body.pos))
                    .local_anchor2(Vector::ZERO)
                    .limits([h.range[0] as f32, h.range[1] as f32])
                    .contacts_enabled(false);
                let jh = world.insert_impulse_joint(bodies[p], handle, joint);
                actuators.push(Actuator {
                    joint: jh,
                    parent: bodies[p],
                    child: handle,
                    axis: v3(h.axis),
                    lo: h.range[0],
                    hi: h.range[1],
                    max_torque: h.max_torque,
                });
            }
            bodies.push(handle);
            colliders.push(hs);
        }
        self.world = world;
        self.bodies = bodies;
        self.colliders = colliders;
        self.actuators = actuators;
    }

    /// Joint angles and angular velocities, in action order.
    pub fn joint_state(&self) -> Vec<(f64, f64)> {
        self.actuators
            .iter()
            .map(|a| {
                let (p, c) = (&self.world.bodies[a.parent], &self.world.bodies[a.child]);
                let joint = self.world.impulse_joints.get(a.joint).expect("joint exists");
                let q =
                    joint.data.as_revolute().expect("hinges are revolute").angle(p.rotation(), c.rotation());
                // rapier reads the angle in [-π, π]; unwrap it around the range's centre so a
                // range reaching past ±π (the cheetah's ffoot, [-3.1, -0.3]) reads continuously.
                let centre = 0.5 * (a.lo + a.hi);
                let q = centre + (q as f64 - centre + PI).rem_euclid(2.0 * PI) - PI;
                let axis = *p.rotation() * a.axis;
                let qd = (c.angvel() - p.angvel()).dot(axis);
                (q, qd as f64)
            })
            .collect()
    }

    /// Floor contact (0/1) of each part in the robot's foot list.
    fn read_contacts(&mut self) {
        for (flag, &body) in self.feet_contact.iter_mut().zip(&self.robot.feet) {
            let touching = self.colliders[body].iter().any(|&c| {
                self.world.narrow_phase.contact_pairs_with(c).any(|pair| pair.has_any_active_contact())
            });
            *flag = if touching { 1.0 } else { 0.0 };
        }
    }

    /// Torso COM z, torso (roll, pitch, yaw), mean part COM (x, y), torso COM velocity.
    fn base(&self) -> (f64, [f64; 3], [f64; 2], [f64; 3]) {
        let torso = &self.world.bodies[self.bodies[0]];
        let com = torso.center_of_mass();
        let (yaw, pitch, roll) = torso.rotation().to_euler(rapier3d::glamx::EulerRot::ZYX);
        let n = self.bodies.len() as f64;
        let (mut mx, mut my) = (0.0, 0.0);
        for &b in &self.bodies {
            let c = self.world.bodies[b].center_of_mass();
            mx += c.x as f64 / n;
            my += c.y as f64 / n;
        }
        let v = torso.linvel();
        (
            com.z as f64,
            [roll as f64, pitch as f64, yaw as f64],
            [mx, my],
            [v.x as f64, v.y as f64, v.z as f64],
        )
    }

    /// PyBullet's `calc_state`: the clipped observation, the joints at their limits, the
    /// scaled joint speeds, torso z and pitch, and the distance to the target.
    fn calc_state(&mut self) -> State {
        self.read_contacts();
        let (z, rpy, xy, v) = self.base();
        if self.initial_z.is_nan() {
            self.initial_z = z;
        }
        let yaw = rpy[2];
        let target_theta = (0.0 - xy[1]).atan2(TARGET_X - xy[0]);
        let target_dist = ((0.0 - xy[1]).powi(2) + (TARGET_X - xy[0]).powi(2)).sqrt();
        let angle_to_target = target_theta - yaw;
        let (s, c) = (-yaw).sin_cos();
        let (vx, vy) = (c * v[0] - s * v[1], s * v[0] + c * v[1]);
        let mut obs = Vec::with_capacity(self.spec.obs_dim);
        obs.extend([
            z - self.initial_z,
            angle_to_target.sin(),
            angle_to_target.cos(),
            0.3 * vx,
            0.3 * vy,
            0.3 * v[2],
            rpy[0],
            rpy[1],
        ]);
        let mut at_limit = 0usize;
        let mut speeds = Vec::with_capacity(self.actuators.len());
        for (a, (q, qd)) in self.actuators.iter().zip(self.joint_state()) {
            let mid = 0.5 * (a.lo + a.hi);
            let scaled = 2.0 * (q - mid) / (a.hi - a.lo);
            at_limit += usize::from(scaled.abs() > 0.99);
            speeds.push(0.1 * qd);
            obs.extend([scaled, 0.1 * qd]);
        }
        obs.extend(&self.feet_contact);
        for x in &mut obs {
            *x = x.clamp(-OBS_CLIP, OBS_CLIP);
        }
        State { obs, at_limit, speeds, z, pitch: rpy[1], target_dist }
    }

    fn alive(&self, z: f64, pitch: f64) -> f64 {
        let ok = match self.robot.alive {
            AliveRule::PitchAndNoContact { contacts } => {
                pitch.abs() < 1.0 && contacts.iter().all(|&i| self.feet_contact[i] == 0.0)
            }
            AliveRule::Height { min_z } => z > min_z,
            AliveRule::HeightAndPitch { min_z } => z > min_z && pitch.abs() < 1.0,
        };
        if ok { 1.0 } else { -1.0 }
    }

    /// Where every shape is now, for rendering.
    pub fn snapshot(&self) -> Snapshot {
        let mut segments = vec![];
        for (body, &h) in self.robot.bodies.iter().zip(&self.bodies) {
            let pose = self.world.bodies[h].position();
            let w = |p: [f64; 3]| {
                let q = pose * v3(p);
                [q.x as f64, q.y as f64, q.z as f64]
            };
            for s in &body.shapes {
                segments.push(match *s {
                    Shape::Capsule { a, b, radius } => (w(a), w(b), radius),
                    Shape::Sphere { center, radius } => (w(center), w(center), radius),
                });
            }
        }
        Snapshot { segments }
    }

    /// Pushes the root with velocity `v` (m/s) along x, for tests of the progress term.
    pub fn set_root_velocity_x(&mut self, v: f64) {
        for &b in &self.bodies {
            let rb = &mut self.world.bodies[b];
            let mut lin = rb.linvel();
            lin.x = v as f32;
            rb.set_linvel(lin, true);
        }
    }

    /// Total mass of the robot, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|&b| self.world.bodies[b].mass() as f64).sum()
    }
}

struct State {
    obs: Vec<f64>,
    at_limit: usize,
    speeds: Vec<f64>,
    z: f64,
    pitch: f64,
    target_dist: f64,
}

impl Env for Locomotion {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Vec<f64> {
        if let Some(s) = seed {
            self.rng = Rng::new(s);
        }
        let q: Vec<f64> = (0..self.spec.act_dim).map(|_| self.rng.uniform_in(-0.1, 0.1)).collect();
        self.build(&q);
        // Contacts are known only after collision detection: run it once with no time passing.
        self.world.integration_parameters.dt = 0.0;
        self.world.step();
        self.world.integration_parameters.dt = DT as f32;
        self.elapsed = 0;
        self.over = false;
        self.initial_z = f64::NAN;
        let state = self.calc_state();
        self.potential = -state.target_dist / DT;
        state.obs
    }

    fn step(&mut self, action: &[f64]) -> Result<Step, EnvError> {
        if action.len() != self.spec.act_dim {
            return Err(EnvError::ActionLength {
                env: self.spec.name.clone(),
                expected: self.spec.act_dim,
                got: action.len(),
            });
        }
        if let Some((index, &value)) = action.iter().enumerate().find(|(_, a)| !a.is_finite()) {
            return Err(EnvError::ActionNotFinite { index, value });
        }
        if self.over {
            return Err(EnvError::EpisodeOver);
        }
        for &b in &self.bodies {
            self.world.bodies[b].reset_torques(false);
        }
        for (a, &u) in self.actuators.iter().zip(action) {
            let torque = (a.max_torque * u.clamp(-1.0, 1.0)) as f32;
            let axis = *self.world.bodies[a.parent].rotation() * a.axis;
            self.world.bodies[a.child].add_torque(axis * torque, true);
            self.world.bodies[a.parent].add_torque(axis * -torque, true);
        }
        self.world.step();
        self.elapsed += 1;
        let state = self.calc_state();
        let alive = self.alive(state.z, state.pitch);
        let old = self.potential;
        self.potential = -state.target_dist / DT;
        let n = action.len() as f64;
        let electricity = -2.0 * action.iter().zip(&state.speeds).map(|(a, s)| (a * s).abs()).sum::<f64>()
            / n
            - 0.1 * action.iter().map(|a| a * a).sum::<f64>() / n;
        let terms = RewardTerms {
            alive,
            progress: self.potential - old,
            electricity,
            joints_at_limit: -0.1 * state.at_limit as f64,
        };
        let terminated = self.robot.terminates && alive < 0.0;
        let truncated = !terminated && self.elapsed >= MAX_EPISODE_STEPS;
        self.over = terminated || truncated;
        Ok(Step { obs: state.obs, reward: terms.total(), terms, terminated, truncated })
    }
}
