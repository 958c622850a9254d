//! The three robots as data, transcribed from PyBullet's MJCF models (`half_cheetah.xml`,
//! `ant.xml`, `hopper.xml`) and `robot_locomotors.py` (SPEC §2, "Environments").
//!
//! Conventions: z up, x forward. Every body frame sits at its joint (MJCF `body pos`, relative
//! to the parent) and has the identity orientation at rest, as in the MJCF files. Shapes are in
//! the body frame. A MuJoCo capsule `pos p, axisangle (0 1 0 θ), size (r, h)` becomes the
//! segment `p ± h (sin θ, 0, cos θ)` of radius r.
//!
//! Shapes are for contact only. Masses, centres of mass and inertias are PyBullet's own, as
//! `getDynamicsInfo` reports them (dumped by `benches/pybullet/reference.py facts` into
//! `tests/fixtures/pybullet_<env>.json`, and checked against it by `tests/pybullet_parity.rs`):
//! density 1000 over the capsules, the cheetah's feet 10 kg each, inertias from the MJCF
//! importer's bounding-box approximation, and the COM at the link frame for capsules placed with
//! `axisangle` (every cheetah link: at its joint) but at the geometric centre for `fromto` ones.

use std::f64::consts::PI;

/// A collision shape in its body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// Segment `a → b` swept by a sphere of radius `radius`.
    Capsule { a: [f64; 3], b: [f64; 3], radius: f64 },
    /// Sphere at `center`.
    Sphere { center: [f64; 3], radius: f64 },
}

/// A hinge between a body and its parent, at the body's origin.
#[derive(Clone, Debug, PartialEq)]
pub struct Hinge {
    /// Joint name, as in the MJCF.
    pub name: &'static str,
    /// Rotation axis in the parent (= child, at rest) frame, unit length.
    pub axis: [f64; 3],
    /// Angle limits `[lo, hi]` in radians.
    pub range: [f64; 2],
    /// Maximum torque, N·m: `power · power_coef` of PyBullet.
    pub max_torque: f64,
    /// Squared length of the MJCF's axis as written (2 for the Ant's ankles, `-1 1 0`).
    /// Bullet keeps the axis unnormalised: its generalised inertia along the joint is this many
    /// times the physical one, so a motor torque accelerates the joint this many times slower.
    pub axis_length_sq: f64,
}

/// One rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Part name, as in the MJCF.
    pub name: &'static str,
    /// Index of the parent body (`None` for the root).
    pub parent: Option<usize>,
    /// Origin in the parent frame (the root's: in the world).
    pub pos: [f64; 3],
    /// Collision shapes.
    pub shapes: Vec<Shape>,
    /// PyBullet's links rigidly part of this body (one, or the Ant torso's sphere and its four
    /// fixed leg stubs), each with its mass properties in this body's frame.
    pub inertial: Vec<Inertial>,
    /// The hinge to the parent (`None` for the root).
    pub hinge: Option<Hinge>,
}

/// Mass properties of one PyBullet link, in the frame of the body that carries it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// PyBullet's link name (an entry of `robot.parts`).
    pub name: &'static str,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: [f64; 3],
    /// Principal moments of inertia about the COM, kg·m², axes parallel to the body frame.
    pub inertia: [f64; 3],
}

/// A point whose x, y enter PyBullet's `body_xyz` mean (and so the progress term): every entry
/// of `robot.parts`, including the massless helper links and the floor.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// PyBullet's name, or `joint:<name>` / `root:<i>` for the helper links of a hinge / of the
    /// planar root.
    pub name: String,
    /// The body carrying the point (`None`: the floor, fixed at the world origin).
    pub body: Option<usize>,
    /// The point in the body frame.
    pub point: [f64; 3],
}

/// How the root moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Root {
    /// Slide x, slide z, hinge y: every body is confined to the x–z plane.
    Planar,
    /// Six degrees of freedom.
    Free,
}

/// PyBullet's `alive_bonus`: +1 when the condition holds, -1 otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AliveRule {
    /// HalfCheetah: `|pitch| < 1` and none of the listed contact flags set (its thighs and shins).
    PitchAndNoContact { contacts: [usize; 4] },
    /// Ant: torso z above the threshold.
    Height { min_z: f64 },
    /// Hopper: torso z above the threshold and `|pitch| < 1`.
    HeightAndPitch { min_z: f64 },
}

/// A robot: bodies (joint order = body order), feet whose floor contacts enter the observation,
/// the floor friction, and its alive and termination rules.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// Environment name.
    pub name: &'static str,
    /// Bodies, root first, parents before children.
    pub bodies: Vec<Body>,
    /// Root joint.
    pub root: Root,
    /// Bodies whose floor contact is observed, in PyBullet's `foot_list` order.
    pub feet: Vec<usize>,
    /// Lateral friction of the robot's links (PyBullet: 0.8, the Ant 1.5); Bullet multiplies it
    /// with the floor's [`FLOOR_FRICTION`].
    pub friction: f64,
    /// Where PyBullet's planar root joint (and its three helper links) sits, in the torso frame:
    /// the Hopper's at floor level, 1.25 m below the torso; the cheetah's at the torso.
    pub root_frame: [f64; 3],
    /// The alive bonus rule.
    pub alive: AliveRule,
    /// Whether `alive < 0` ends the episode (Ant, Hopper) or not (HalfCheetah).
    pub terminates: bool,
}

impl Robot {
    /// The hinges in joint (= action) order.
    pub fn hinges(&self) -> impl Iterator<Item = (usize, &Hinge)> {
        self.bodies.iter().enumerate().filter_map(|(i, b)| b.hinge.as_ref().map(|h| (i, h)))
    }

    /// Number of actuated joints.
    pub fn act_dim(&self) -> usize {
        self.hinges().count()
    }

    /// PyBullet's `robot.parts`, in no particular order: the three helper links of a planar root,
    /// each link's COM, each hinge's helper link at the joint, and the floor. `body_xyz` is the
    /// mean of their x and y (11 parts for the Hopper, 17 for the cheetah, 22 for the Ant).
    pub fn parts(&self) -> Vec<Part> {
        let mut parts = vec![];
        if self.root == Root::Planar {
            for i in 0..3 {
                parts.push(Part { name: format!("root:{i}"), body: Some(0), point: self.root_frame });
            }
        }
        for (i, body) in self.bodies.iter().enumerate() {
            if let Some(h) = &body.hinge {
                parts.push(Part { name: format!("joint:{}", h.name), body: Some(i), point: [0.0; 3] });
            }
            for link in &body.inertial {
                parts.push(Part { name: link.name.to_string(), body: Some(i), point: link.com });
            }
        }
        parts.push(Part { name: "floor".into(), body: None, point: [0.0; 3] });
        parts
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().flat_map(|b| &b.inertial).map(|l| l.mass).sum()
    }

    /// Observation size: 8 base values, 2 per joint, 1 per foot.
    pub fn obs_dim(&self) -> usize {
        8 + 2 * self.act_dim() + self.feet.len()
    }
}

/// Lateral friction of PyBullet's stadium floor (`scene_stadium.py`).
pub const FLOOR_FRICTION: f64 = 0.8;

fn deg(x: f64) -> f64 {
    x * PI / 180.0
}

/// MuJoCo capsule `pos, axisangle (0 1 0 θ), size (r, h)` as a segment.
fn capsule_y(pos: [f64; 3], theta: f64, radius: f64, half: f64) -> Shape {
    let (s, c) = theta.sin_cos();
    let d = [half * s, 0.0, half * c];
    Shape::Capsule {
        a: [pos[0] - d[0], pos[1] - d[1], pos[2] - d[2]],
        b: [pos[0] + d[0], pos[1] + d[1], pos[2] + d[2]],
        radius,
    }
}

fn link(name: &'static str, mass: f64, com: [f64; 3], inertia: [f64; 3]) -> Vec<Inertial> {
    vec![Inertial { name, mass, com, inertia }]
}

fn capsule(a: [f64; 3], b: [f64; 3], radius: f64) -> Shape {
    Shape::Capsule { a, b, radius }
}

fn hinge(name: &'static str, axis: [f64; 3], range: [f64; 2], max_torque: f64) -> Option<Hinge> {
    let sq = axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2];
    let n = sq.sqrt();
    Some(Hinge { name, axis: [axis[0] / n, axis[1] / n, axis[2] / n], range, max_torque, axis_length_sq: sq })
}

/// PyBullet's HalfCheetah: obs 26, act 6. Power 0.9 × coefs 120, 90, 60, 140, 60, 30.
pub fn half_cheetah() -> Robot {
    let y = [0.0, 1.0, 0.0];
    let r = 0.046;
    let body = |name, parent, pos, shapes, inertial, hinge| Body {
        name,
        parent: Some(parent),
        pos,
        shapes,
        inertial,
        hinge,
    };
    Robot {
        name: "half-cheetah",
        bodies: vec![
            Body {
                name: "torso",
                parent: None,
                pos: [0.0, 0.0, 0.7],
                shapes: vec![
                    capsule([-0.5, 0.0, 0.0], [0.5, 0.0, 0.0], r),
                    capsule_y([0.6, 0.0, 0.1], 0.87, r, 0.15),
                ],
                inertial: link("torso", 9.4573334, [0.0; 3], [0.1185095, 1.5646349, 1.4927563]),
                hinge: None,
            },
            body(
                "bthigh",
                0,
                [-0.5, 0.0, 0.0],
                vec![capsule_y([0.1, 0.0, -0.13], -3.8, r, 0.145)],
                link("bthigh", 2.335527, [0.0; 3], [0.026653, 0.0432892, 0.0199309]),
                hinge("bthigh", y, [-0.52, 1.05], 108.0),
            ),
            body(
                "bshin",
                1,
                [0.16, 0.0, -0.25],
                vec![capsule_y([-0.14, 0.0, -0.07], -2.03, r, 0.15)],
                link("bshin", 2.4020032, [0.0; 3], [0.0148346, 0.0439253, 0.0324791]),
                hinge("bshin", y, [-0.785, 0.785], 81.0),
            ),
            body(
                "bfoot",
                2,
                [-0.28, 0.0, -0.14],
                vec![capsule_y([0.03, 0.0, -0.097], -0.27, r, 0.094)],
                link("bfoot", 10.0, [0.0; 3], [0.0792771, 0.0944602, 0.0292898]),
                hinge("bfoot", y, [-0.4, 0.785], 54.0),
            ),
            body(
                "fthigh",
                0,
                [0.5, 0.0, 0.0],
                vec![capsule_y([-0.07, 0.0, -0.12], 0.52, r, 0.133)],
                link("fthigh", 2.1759844, [0.0; 3], [0.0245668, 0.0350762, 0.013579]),
                hinge("fthigh", y, [-1.5, 0.8], 126.0),
            ),
            body(
                "fshin",
                4,
                [-0.14, 0.0, -0.24],
                vec![capsule_y([0.065, 0.0, -0.09], -0.6, r, 0.106)],
                link("fshin", 1.8170134, [0.0; 3], [0.0151693, 0.0231691, 0.010563]),
                hinge("fshin", y, [-1.2, 1.1], 54.0),
            ),
            body(
                "ffoot",
                5,
                [0.13, 0.0, -0.18],
                vec![capsule_y([0.045, 0.0, -0.07], -0.6, r, 0.07)],
                link("ffoot", 10.0, [0.0; 3], [0.0564331, 0.0850624, 0.042736]),
                hinge("ffoot", y, [-3.1, -0.3], 27.0),
            ),
        ],
        root: Root::Planar,
        // foot_list = ffoot, fshin, fthigh, bfoot, bshin, bthigh
        feet: vec![6, 5, 4, 3, 2, 1],
        friction: 0.8,
        root_frame: [0.0; 3],
        alive: AliveRule::PitchAndNoContact { contacts: [1, 2, 4, 5] },
        terminates: false,
    }
}

/// PyBullet's Ant: obs 28, act 8. Power 2.5 × coef 100 = 250 N·m per joint; friction 1.5.
/// PyBullet's torso is five links (the sphere and four fixed leg stubs); here they are one body.
pub fn ant() -> Robot {
    let z = [0.0, 0.0, 1.0];
    let r = 0.08;
    // (x sign, y sign, ankle axis, ankle range) of legs 1–4: front left, front right, back, right back.
    let legs = [
        (1.0, 1.0, [-1.0, 1.0, 0.0], [deg(30.0), deg(100.0)]),
        (-1.0, 1.0, [1.0, 1.0, 0.0], [deg(-100.0), deg(-30.0)]),
        (-1.0, -1.0, [-1.0, 1.0, 0.0], [deg(-100.0), deg(-30.0)]),
        (1.0, -1.0, [1.0, 1.0, 0.0], [deg(30.0), deg(100.0)]),
    ];
    let names = [
        ("front_left_leg", "hip_1", "ankle_1", "aux_1", "front_left_foot"),
        ("front_right_leg", "hip_2", "ankle_2", "aux_2", "front_right_foot"),
        ("left_back_leg", "hip_3", "ankle_3", "aux_3", "left_back_foot"),
        ("right_back_leg", "hip_4", "ankle_4", "aux_4", "right_back_foot"),
    ];
    // getDynamicsInfo: the torso sphere, then per leg the fixed stub, the thigh (`aux_i`) and the
    // lower leg (`*_foot`); stub and thigh are the same capsule, COMs at their geometric centres.
    const LEG: (f64, [f64; 3]) = (7.8315504, [0.1639405, 0.1639405, 0.252698]);
    const FOOT: (f64, [f64; 3]) = (13.5184404, [0.5263179, 0.5263179, 0.9228589]);
    let mut torso_shapes = vec![Shape::Sphere { center: [0.0; 3], radius: 0.25 }];
    let mut torso_links = link("torso", 65.4498469, [0.0; 3], [1.6362462; 3]);
    let mut bodies = vec![];
    for (i, &(sx, sy, axis, range)) in legs.iter().enumerate() {
        let (stub, hip, ankle, aux, foot) = names[i];
        torso_shapes.push(capsule([0.0; 3], [0.2 * sx, 0.2 * sy, 0.0], r));
        torso_links.extend(link(stub, LEG.0, [0.1 * sx, 0.1 * sy, 0.0], LEG.1));
        let thigh = 1 + 2 * i;
        bodies.push(Body {
            name: aux,
            parent: Some(0),
            pos: [0.2 * sx, 0.2 * sy, 0.0],
            shapes: vec![capsule([0.0; 3], [0.2 * sx, 0.2 * sy, 0.0], r)],
            inertial: link(aux, LEG.0, [0.1 * sx, 0.1 * sy, 0.0], LEG.1),
            hinge: hinge(hip, z, [deg(-40.0), deg(40.0)], 250.0),
        });
        bodies.push(Body {
            name: foot,
            parent: Some(thigh),
            pos: [0.2 * sx, 0.2 * sy, 0.0],
            shapes: vec![capsule([0.0; 3], [0.4 * sx, 0.4 * sy, 0.0], r)],
            inertial: link(foot, FOOT.0, [0.2 * sx, 0.2 * sy, 0.0], FOOT.1),
            hinge: hinge(ankle, axis, range, 250.0),
        });
    }
    bodies.insert(
        0,
        Body {
            name: "torso",
            parent: None,
            pos: [0.0, 0.0, 0.75],
            shapes: torso_shapes,
            inertial: torso_links,
            hinge: None,
        },
    );
    Robot {
        name: "ant",
        bodies,
        root: Root::Free,
        feet: vec![2, 4, 6, 8],
        friction: 1.5,
        root_frame: [0.0; 3],
        alive: AliveRule::Height { min_z: 0.26 },
        terminates: true,
    }
}

/// PyBullet's Hopper: obs 15, act 3. Power 0.75 × coef 100 = 75 N·m per joint.
pub fn hopper() -> Robot {
    let y = [0.0, -1.0, 0.0];
    Robot {
        name: "hopper",
        bodies: vec![
            Body {
                name: "torso",
                parent: None,
                pos: [0.0, 0.0, 1.25],
                shapes: vec![capsule([0.0, 0.0, 0.2], [0.0, 0.0, -0.2], 0.05)],
                inertial: link("torso", 3.6651923, [0.0, 0.0, 0.0], [0.1126436, 0.1126436, 0.019792]),
                hinge: None,
            },
            Body {
                name: "thigh",
                parent: Some(0),
                pos: [0.0, 0.0, -0.2],
                shapes: vec![capsule([0.0; 3], [0.0, 0.0, -0.45], 0.05)],
                inertial: link("thigh", 4.0578901, [0.0, 0.0, -0.225], [0.145171, 0.145171, 0.0219126]),
                hinge: hinge("thigh_joint", y, [deg(-150.0), 0.0], 75.0),
            },
            Body {
                name: "leg",
                parent: Some(1),
                pos: [0.0, 0.0, -0.45],
                shapes: vec![capsule([0.0; 3], [0.0, 0.0, -0.5], 0.04)],
                inertial: link("leg", 2.7813567, [0.0, 0.0, -0.25], [0.1068968, 0.1068968, 0.0118671]),
                hinge: hinge("leg_joint", y, [deg(-150.0), 0.0], 75.0),
            },
            Body {
                name: "foot",
                parent: Some(2),
                pos: [0.0, 0.0, -0.5],
                shapes: vec![capsule([-0.13, 0.0, 0.0], [0.26, 0.0, 0.0], 0.06)],
                inertial: link("foot", 5.3155744, [0.065, 0.0, 0.0], [0.0354372, 0.1719145, 0.1719145]),
                hinge: hinge("foot_joint", y, [deg(-45.0), deg(45.0)], 75.0),
            },
        ],
        root: Root::Planar,
        feet: vec![3],
        friction: 0.8,
        root_frame: [0.0, 0.0, -1.25],
        alive: AliveRule::HeightAndPitch { min_z: 0.8 },
        terminates: true,
    }
}
