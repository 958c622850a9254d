//! PyBullet's `WalkerBase` logic on a rapier3d world: reset, torque control, the observation
//! (`calc_state`), the reward terms and the alive/termination rules (SPEC §2).

use std::f64::consts::PI;

use rapier3d::prelude::*;

use super::physics::{AxisModel, Physics};
use super::robots::{AliveRule, FLOOR_FRICTION, Robot, Root, Shape};
use super::{DT, Env, EnvError, EnvSpec, MAX_EPISODE_STEPS, OBS_CLIP, RewardTerms, Step};
use crate::rng::Rng;

/// Gravity, m/s² (PyBullet's stadium scene).
const GRAVITY: f32 = 9.8;
/// btMultiBody's linear and angular damping coefficient k: a drag `m·v·(k + k·|v|)` on every
/// link and `I·ω·(k + k·|ω|)` on its rotation (`btMultiBody.cpp`).
pub const BULLET_DAMPING: f64 = 0.04;
/// A foot touches the floor when its deepest contact point is within this distance, m. Bullet's
/// `getContactPoints` reports manifold points up to its breaking threshold (0.02 m), so feet
/// just above the floor count; 0.01 is the value that agrees best with PyBullet's flags over
/// the replayed action file's first 50 steps (cheetah / Ant / Hopper: 78 / 90 / 82% of flags
/// agree, against 75 / 76 / 73% at 0 and 78 / 92 / 73% at 0.02; `examples/parity_trace.rs`;
/// measured on the first model, [`Sim::MotorOnlyAnkles`](super::Sim): with Bullet's ankles the
/// Ant's flags agree on 80% at 0.01).
const CONTACT_DISTANCE: f32 = 0.01;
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
    /// The limits rapier enforces now: the range, widened to the reset angle when that lies
    /// outside it, narrowing as the joint moves in (see [`Locomotion::hold_limits`]).
    held: [f64; 2],
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    /// Axis in the parent's frame.
    axis: Vector,
    lo: f64,
    hi: f64,
    max_torque: f64,
    /// Bullet's unnormalised-axis factor ([`Hinge::axis_length_sq`](super::robots::Hinge)).
    axis_length_sq: f64,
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
///
/// What is PyBullet's (issue 12; `tests/pybullet_parity.rs` checks it against PyBullet 3.2.7):
/// - masses, COMs and inertias set explicitly to `getDynamicsInfo`'s values (the colliders
///   carry no mass);
/// - friction combined by multiplying (links 0.8 or 1.5 × floor 0.8), as Bullet does;
/// - Bullet's link damping [`BULLET_DAMPING`], as rapier damping coefficients `k(1 + |v|)`
///   refreshed before every step;
/// - `body_xyz` (and so the progress term) the mean over all of `robot.parts`, helper links
///   and floor included ([`Robot::parts`](super::robots::Robot::parts));
/// - the observation and the cheetah's alive check read the previous step's foot contacts;
/// - joint limits that stop a joint without pulling it back: a joint reset outside its range
///   (the noise puts the Ant's ankles and the Hopper's hips there) stays there until something
///   moves it inward;
/// - a non-finite state ends the episode (`Step::diverged`; rapier's quarantine of a body whose
///   state went non-finite counts as one).
/// - the Ant's ankles move as Bullet's unnormalised axis `(±1, 1, 0)` makes them: the foot's
///   angle advances `1/√2` of the rate its angular velocity says, under a motor torque and
///   under a contact load alike ([`AxisModel::Bullet`]; the first model matched only the
///   motor side, [`AxisModel::MotorOnly`]).
///
/// What is not: rapier detects contacts once per env step and solves them over the substeps
/// (Bullet detects them every substep), its joints are constraints solved beside the contacts
/// (Bullet's are exact, in reduced coordinates), and its soft constraints are not Bullet's.
pub struct Locomotion {
    robot: Robot,
    physics: Physics,
    spec: EnvSpec,
    world: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    colliders: Vec<Vec<ColliderHandle>>,
    actuators: Vec<Actuator>,
    /// `robot.parts` as (body, point in its frame); `None` is the floor at the origin.
    parts: Vec<(Option<RigidBodyHandle>, Vector)>,
    /// Joint angles read by the last `calc_state`, in action order.
    angles: Vec<f64>,
    rng: Rng,
    elapsed: usize,
    over: bool,
    initial_z: f64,
    potential: f64,
    feet_contact: Vec<f64>,
}

impl Locomotion {
    /// An environment for `robot` integrated with `physics` (a task's own is
    /// [`Sim::physics`](super::Sim::physics)), seeded with 0 until the first `reset(Some(seed))`.
    ///
    /// # Panics
    /// Under [`AxisModel::Bullet`], if a hinge with an unnormalised axis carries a body below its
    /// link: the lag turns that link alone (the Ant's ankles carry only its feet).
    pub fn with_physics(robot: Robot, physics: Physics) -> Self {
        if physics.axes == AxisModel::Bullet {
            for (i, b) in robot.bodies.iter().enumerate() {
                let unnormalised = b.hinge.as_ref().is_some_and(|h| h.axis_length_sq != 1.0);
                assert!(
                    !unnormalised || robot.bodies.iter().all(|c| c.parent != Some(i)),
                    "{}: {} has an unnormalised axis and bodies below it, which its lag would leave behind",
                    robot.name,
                    b.name
                );
            }
        }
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
            parts: vec![],
            angles: vec![],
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
        world.integration_parameters.dt = (DT / self.physics.world_steps.max(1) as f64) as f32;
        world.integration_parameters.num_solver_iterations = self.physics.substeps.max(1);
        world.integration_parameters.num_internal_pgs_iterations = self.physics.solver_iterations.max(1);
        let friction = self.robot.friction as f32;
        let floor = world.insert_body(RigidBodyBuilder::fixed());
        world.insert_collider(
            ColliderBuilder::halfspace(rapier3d::na::Unit::new_unchecked(Vector::Z))
                .friction(FLOOR_FRICTION as f32)
                .friction_combine_rule(CoefficientCombineRule::Multiply)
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
            let mprops = body
                .inertial
                .iter()
                .map(|l| MassProperties::new(v3(l.com), l.mass as f32, v3(l.inertia)))
                .fold(MassProperties::default(), |a, b| a + b);
            let mut rb =
                RigidBodyBuilder::dynamic().pose(pose).can_sleep(false).additional_mass_properties(mprops);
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
                hs.push(
                    world.insert_collider(
                        builder
                            .density(0.0)
                            .friction(friction)
                            .friction_combine_rule(CoefficientCombineRule::Multiply)
                            .collision_groups(InteractionGroups::new(PARTS, FLOOR, InteractionTestMode::And)),
                        Some(handle),
                    ),
                );
            }
            if let (Some(p), Some(h)) = (body.parent, &body.hinge) {
                let q0 = q[actuators.len()];
                let held = [h.range[0].min(q0), h.range[1].max(q0)];
                let joint = RevoluteJointBuilder::new(v3(h.axis))
                    .local_anchor1(v3(body.pos))
                    .local_anchor2(Vector::ZERO)
                    .limits([held[0] as f32, held[1] as f32])
                    .contacts_enabled(false);
                let jh = world.insert_impulse_joint(bodies[p], handle, joint);
                actuators.push(Actuator {
                    joint: jh,
                    held,
                    parent: bodies[p],
                    child: handle,
                    axis: v3(h.axis),
                    lo: h.range[0],
                    hi: h.range[1],
                    max_torque: h.max_torque,
                    axis_length_sq: h.axis_length_sq,
                });
            }
            bodies.push(handle);
            colliders.push(hs);
        }
        self.parts =
            self.robot.parts().into_iter().map(|p| (p.body.map(|i| bodies[i]), v3(p.point))).collect();
        // rapier folds the additional mass properties in at the next step; do it now so the
        // body reports them (and its COM) from the start.
        for &b in &bodies {
            let PhysicsWorld { bodies: set, colliders: cs, .. } = &mut world;
            set[b].recompute_mass_properties_from_colliders(cs);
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
                let axis = *p.rotation() * a.axis;
                let qd = (c.angvel() - p.angvel()).dot(axis) as f64 / self.axis_rate(a);
                (self.joint_angle(a), qd)
            })
            .collect()
    }

    /// One hinge's angle, unwrapped around its range's centre.
    fn joint_angle(&self, a: &Actuator) -> f64 {
        let (p, c) = (&self.world.bodies[a.parent], &self.world.bodies[a.child]);
        let joint = self.world.impulse_joints.get(a.joint).expect("joint exists");
        let q = joint.data.as_revolute().expect("hinges are revolute").angle(p.rotation(), c.rotation());
        // rapier reads the angle in [-π, π]; unwrap it around the range's centre so a range
        // reaching past ±π (the cheetah's ffoot, [-3.1, -0.3]) reads continuously.
        let centre = 0.5 * (a.lo + a.hi);
        centre + (q as f64 - centre + PI).rem_euclid(2.0 * PI) - PI
    }

    /// `|s|` under [`AxisModel::Bullet`] (a link's angular velocity per unit of `q̇`), else 1.
    fn axis_rate(&self, a: &Actuator) -> f64 {
        match self.physics.axes {
            AxisModel::Bullet => a.axis_length_sq.sqrt(),
            AxisModel::MotorOnly => 1.0,
        }
    }

    /// One rapier world step, then, under [`AxisModel::Bullet`], its lag: every hinge with
    /// `|s| ≠ 1` whose angle moved by `Δ` in the step is turned back about its axis, through its
    /// anchor, by `Δ(1 − 1/|s|)`, keeping the child's angular velocity and making its linear
    /// velocity the rigid one about the anchor. Only leaf links (the Ant's feet) carry such axes
    /// ([`Locomotion::with_physics`] refuses others), so nothing below them has to follow.
    fn step_world(&mut self) {
        if self.physics.axes != AxisModel::Bullet {
            self.world.step();
            return;
        }
        // Only the unnormalised hinges' angles are read, before and after the step.
        let lagged = |a: &&Actuator| a.axis_length_sq != 1.0;
        let before: Vec<f64> = self.actuators.iter().filter(lagged).map(|a| self.joint_angle(a)).collect();
        self.world.step();
        for (a, q0) in self.actuators.iter().filter(lagged).zip(before) {
            let back = ((self.joint_angle(a) - q0) * (1.0 - 1.0 / a.axis_length_sq.sqrt())) as f32;
            let p = &self.world.bodies[a.parent];
            let axis = *p.rotation() * a.axis;
            let c = &self.world.bodies[a.child];
            let anchor = c.translation();
            let rotation = Rotation::from_axis_angle(axis, -back) * *c.rotation();
            let (w, v_anchor) = (c.angvel(), p.velocity_at_point(anchor));
            let c = &mut self.world.bodies[a.child];
            c.set_position(Pose::from_parts(anchor, rotation), false);
            let com = c.center_of_mass();
            c.set_linvel(v_anchor + w.cross(com - anchor), false);
        }
    }

    /// Floor contact (0/1) of each part in the robot's foot list, as the last collision
    /// detection found it. PyBullet reads them after `calc_state`, so the observation and the
    /// cheetah's alive check of step t see the contacts of step t − 1 (none at reset).
    fn read_contacts(&mut self) {
        for (flag, &body) in self.feet_contact.iter_mut().zip(&self.robot.feet) {
            let touching = self.colliders[body].iter().any(|&c| {
                self.world.narrow_phase.contact_pairs_with(c).any(|pair| {
                    pair.find_deepest_contact().is_some_and(|(_, contact)| contact.dist <= CONTACT_DISTANCE)
                })
            });
            *flag = if touching { 1.0 } else { 0.0 };
        }
    }

    /// Torso COM z, torso (roll, pitch, yaw), PyBullet's `body_xyz` (x, y): the mean over
    /// [`Robot::parts`](super::robots::Robot::parts), and the torso COM velocity.
    fn base(&self) -> (f64, [f64; 3], [f64; 2], [f64; 3]) {
        let torso = &self.world.bodies[self.bodies[0]];
        let com = torso.center_of_mass();
        let (yaw, pitch, roll) = torso.rotation().to_euler(rapier3d::glamx::EulerRot::ZYX);
        let n = self.parts.len() as f64;
        let (mut mx, mut my) = (0.0, 0.0);
        for &(body, point) in &self.parts {
            if let Some(b) = body {
                let c = self.world.bodies[b].position() * point;
                mx += c.x as f64 / n;
                my += c.y as f64 / n;
            }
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
        self.angles.clear();
        for (a, (q, qd)) in self.actuators.iter().zip(self.joint_state()) {
            self.angles.push(q);
            let mid = 0.5 * (a.lo + a.hi);
            let scaled = 2.0 * (q - mid) / (a.hi - a.lo);
            at_limit += usize::from(scaled.abs() > 0.99);
            speeds.push(0.1 * qd);
            obs.extend([scaled, 0.1 * qd]);
        }
        obs.extend(&self.feet_contact);
        // PyBullet ends the episode on a non-finite state; the values handed on are made finite.
        let finite = obs.iter().all(|x| x.is_finite()) && target_dist.is_finite();
        for x in &mut obs {
            *x = if x.is_finite() { x.clamp(-OBS_CLIP, OBS_CLIP) } else { 0.0 };
        }
        State { obs, at_limit, speeds, z, pitch: rpy[1], target_dist, finite }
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

    /// Starts an episode with the joints at angles `q` (action order), at rest, as PyBullet's
    /// `resetJointState` does; the reset noise is not drawn. Used to replay PyBullet's own reset
    /// states. Returns the first observation.
    ///
    /// # Panics
    /// If `q` does not hold one angle per joint.
    pub fn reset_to(&mut self, q: &[f64]) -> Vec<f64> {
        assert_eq!(q.len(), self.spec.act_dim, "one angle per joint");
        self.start_at(q)
    }

    fn start_at(&mut self, q: &[f64]) -> Vec<f64> {
        self.build(q);
        self.elapsed = 0;
        self.over = false;
        self.initial_z = f64::NAN;
        self.feet_contact.iter_mut().for_each(|c| *c = 0.0);
        let state = self.calc_state();
        self.potential = -state.target_dist / DT;
        state.obs
    }

    /// Bullet's joint limits are one-sided velocity stops with no pull back into the range: a
    /// joint at angle q outside [lo, hi] cannot move further out, but nothing pushes it in
    /// (measured: the Ant's ankles reset near 0°, below their 30° stop, and stay there through
    /// the free fall). rapier's limits pull a joint back, so the limits it enforces are held at
    /// [min(lo, q₀), max(hi, q₀)] from the reset angle q₀ and only ever narrow toward the range
    /// as the joint moves in. Once inside they are the range itself, and a joint pressed against
    /// it stops there, as in Bullet (widening them to follow a loaded joint's small overshoot
    /// would let it creep out: the Ant's ankles then sink step by step until the torso lands).
    fn hold_limits(&mut self) {
        for (a, &q) in self.actuators.iter_mut().zip(&self.angles) {
            let want = [a.held[0].max(a.lo.min(q)), a.held[1].min(a.hi.max(q))];
            if want != a.held {
                a.held = want;
                if let Some(j) = self.world.impulse_joints.get_mut(a.joint, false) {
                    j.data.set_limits(JointAxis::AngX, [want[0] as f32, want[1] as f32]);
                }
            }
        }
    }

    /// The parts' positions (`robot.parts` order) in world coordinates.
    pub fn part_positions(&self) -> Vec<[f64; 3]> {
        self.parts
            .iter()
            .map(|&(body, point)| match body {
                Some(b) => {
                    let c = self.world.bodies[b].position() * point;
                    [c.x as f64, c.y as f64, c.z as f64]
                }
                None => [0.0; 3],
            })
            .collect()
    }

    /// Mass, world centre of mass and principal inertia of each body, as rapier holds them.
    pub fn mass_properties(&self) -> Vec<(f64, [f64; 3], [f64; 3])> {
        self.bodies
            .iter()
            .map(|&b| {
                let mp = self.world.bodies[b].mass_properties().local_mprops;
                let c = self.world.bodies[b].center_of_mass();
                let i = mp.principal_inertia();
                (mp.mass() as f64, [c.x as f64, c.y as f64, c.z as f64], [i.x as f64, i.y as f64, i.z as f64])
            })
            .collect()
    }

    /// Torso centre-of-mass x, m (PyBullet's `body_real_xyz[0]`).
    pub fn torso_x(&self) -> f64 {
        self.world.bodies[self.bodies[0]].center_of_mass().x as f64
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
    /// Every observed value (before clipping) and the distance were finite.
    finite: bool,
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
        self.start_at(&q)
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
        self.hold_limits();
        for &b in &self.bodies {
            let rb = &mut self.world.bodies[b];
            rb.reset_torques(false);
            let k = BULLET_DAMPING as f32;
            let (v, w) = (rb.linvel().length(), rb.angvel().length());
            rb.set_linear_damping(k * (1.0 + v));
            rb.set_angular_damping(k * (1.0 + w));
        }
        for (a, &u) in self.actuators.iter().zip(action) {
            // Bullet's torque on an unnormalised axis s: divided by |s| (AxisModel::Bullet), or by
            // |s|² for its joint acceleration on consistent kinematics (AxisModel::MotorOnly).
            let torque = (a.max_torque * u.clamp(-1.0, 1.0) / (a.axis_length_sq / self.axis_rate(a))) as f32;
            let axis = *self.world.bodies[a.parent].rotation() * a.axis;
            self.world.bodies[a.child].add_torque(axis * torque, true);
            self.world.bodies[a.parent].add_torque(axis * -torque, true);
        }
        for _ in 0..self.physics.world_steps.max(1) {
            self.step_world();
        }
        self.elapsed += 1;
        let state = self.calc_state();
        let alive = self.alive(state.z, state.pitch);
        self.read_contacts();
        let old = self.potential;
        if state.finite {
            self.potential = -state.target_dist / DT;
        }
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
        // rapier catches a non-finite body state itself: it rolls the body back, disables it
        // and reports it in its quarantine. Either way the state PyBullet would see is not finite.
        let diverged = !state.finite || !self.world.quarantine().is_empty();
        let terms = if diverged { RewardTerms { alive, ..RewardTerms::default() } } else { terms };
        let terminated = (self.robot.terminates && alive < 0.0) || diverged;
        let truncated = !terminated && self.elapsed >= MAX_EPISODE_STEPS;
        self.over = terminated || truncated;
        Ok(Step { obs: state.obs, reward: terms.total(), terms, terminated, truncated, diverged })
    }
}
