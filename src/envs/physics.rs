//! How rapier integrates a task: [`Physics`] (substeps, solver iterations, world steps and how a
//! hinge with an unnormalised axis moves) and [`Sim`], the named versions of the model a run
//! states in its config, so that every committed run can be replayed on the model that made it.

use super::EnvName;
use crate::ident::identity;

/// How finely rapier integrates one env step, and how an unnormalised hinge axis moves. A run
/// states its model by [`Sim`], whose [`Sim::physics`] spells these numbers once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Physics {
    /// Substeps per env step (rapier's `num_solver_iterations`). 4: PyBullet's 4 substeps of
    /// 0.0165/4 s.
    pub substeps: usize,
    /// Constraint-solver iterations inside each substep (rapier's
    /// `num_internal_pgs_iterations`). 4 at least: with rapier's default of 1 the Ant's loaded
    /// ankles drift up to 1 rad past their limits (impulse joints converge slowly on its heavy
    /// chains). Bullet solves its contacts with 50 iterations on exact (reduced-coordinate)
    /// joints: more iterations bring a PyBullet-trained Ant gait closer still (BENCHMARKS,
    /// "Placing Ant's plateau"), but no model uses them.
    pub solver_iterations: usize,
    /// rapier world steps per env step, each of `0.0165 / world_steps` s with its own contact
    /// detection (Bullet detects contacts at each of its substeps; one world step detects them
    /// once per env step). 1 in every [`Sim`]; more is for measuring how much a trained gait
    /// rests on the contacts being detected once a step.
    pub world_steps: usize,
    /// How a hinge whose MJCF axis is not of unit length (the Ant's ankles) moves.
    pub axes: AxisModel,
}

impl Default for Physics {
    /// The current model's, for the Hopper and the Ant: `Sim::default().physics()`.
    fn default() -> Self {
        Sim::default().physics()
    }
}

/// Solver iterations of [`Sim::CheetahIterations8`]'s cheetah.
///
/// Calibrated on one quantity, fixed before anything else was compared: the mean alive term per
/// step of the cheetah under uniform random actions (PyBullet 3.2.7: −0.669, which sets how often
/// its thighs and shins touch the floor). Measured with `adapref parity` on the committed
/// fixtures (24 December 2026), 4 / 6 / 8 / 12 / 16 / 32 iterations give −0.552 / −0.638 /
/// −0.682 / −0.736 / −0.762 / −0.801; 8 is the nearest. BENCHMARKS.md, "The cheetah's joints
/// under load", has what the other quantities did.
pub const CHEETAH_SOLVER_ITERATIONS: usize = 8;

identity! {
    /// How a hinge whose MJCF axis `s` is not of unit length moves
    /// ([`Hinge::axis_length_sq`](super::robots::Hinge) `= |s|² = 2` for the Ant's `(±1, 1, 0)`
    /// ankles; a no-op for unit axes).
    ///
    /// Bullet's btMultiBody keeps such an axis as written: the link's angular velocity is `q̇·s`,
    /// while its pose turns by `q` about `s/|s|` (measured on PyBullet 3.2.7: ankle_1 driven at +1
    /// reads `q̇` 6.12 rad/s and a relative angular velocity of 8.66 = √2 · 6.12). In the link's true
    /// angular velocity `u = |s|·q̇` its dynamics are a consistent rigid body's, with the motor
    /// torque divided by `|s|`; only its angle lags, advancing at `u/|s|`. So the foot turns `|s|`
    /// times slower than its velocity says, under a motor torque and under a contact load alike.
    pub enum AxisModel: "axis model" {
        /// The motor side only: the torque divided by `|s|²` on consistent kinematics. A motor
        /// accelerates the joint as Bullet's does, but a contact load moves it `|s|` times faster
        /// (every run made on [`Sim::MotorOnlyAnkles`]).
        MotorOnly = "motor-only",
        /// Bullet's: the torque divided by `|s|`, and after each world step the link is turned
        /// back about its hinge so that its angle advanced `1/|s|` of what rapier integrated, its
        /// angular velocity kept; the joint speed `q̇` is read as `u/|s|`, as PyBullet reports it.
        Bullet = "bullet",
    }
}

identity! {
    /// A version of the rapier model, stated by every run's config (`ppo.sim`) so that a
    /// committed run replays on the model that made it.
    #[derive(Default)]
    pub enum Sim: "simulator model" {
        /// The first model, every run committed before 23 December 2026: the Ant's ankles match
        /// only Bullet's motor side ([`AxisModel::MotorOnly`]), 4 solver iterations. Its Ant
        /// replays PyBullet's recorded random-action runs, but learned gaits do not carry: SB3's
        /// PyBullet-trained Ant policy (3127 there) scores 934 on it (10 episodes).
        MotorOnlyAnkles = "motor-only-ankles",
        /// Bullet's ankles ([`AxisModel::Bullet`]); nothing else changed. The same PyBullet
        /// policy scores 1611 on it (30% → 51%, 10 episodes, `tests/pybullet_parity.rs`), and
        /// adapref PPO's Ant policies trained on it keep 49–101% of their return on PyBullet.
        #[default]
        BulletAnkles = "bullet-ankles",
        /// `bullet-ankles` with the cheetah's joints solved with
        /// [`CHEETAH_SOLVER_ITERATIONS`] iterations a substep instead of 4; the Ant and the Hopper
        /// unchanged bit for bit. At 4, rapier's impulse joints give under a load on the cheetah's
        /// chains (2 kg links carrying 10 kg feet): a shin falling onto its stop passes it by
        /// 0.13 rad and springs back, lifting the torso, and the random-action cheetah keeps its
        /// thighs and shins off the floor more than PyBullet's does (alive −0.552 a step against
        /// −0.669). Not yet the default: the paper-scale HalfCheetah sets were made on
        /// `bullet-ankles`.
        CheetahIterations8 = "cheetah-iterations-8",
    }
}

impl Sim {
    /// How this model integrates the Hopper and the Ant: 4 substeps of 4 solver iterations, one
    /// world step, and its ankles. Private: a caller names the task ([`Sim::physics_for`]).
    fn physics(self) -> Physics {
        let axes = match self {
            Sim::MotorOnlyAnkles => AxisModel::MotorOnly,
            Sim::BulletAnkles | Sim::CheetahIterations8 => AxisModel::Bullet,
        };
        Physics { substeps: 4, solver_iterations: 4, world_steps: 1, axes }
    }

    /// How this model integrates task `env`: [`Sim::physics`], but for
    /// [`Sim::CheetahIterations8`]'s cheetah.
    pub fn physics_for(self, env: EnvName) -> Physics {
        let physics = self.physics();
        match (self, env) {
            (Sim::CheetahIterations8, EnvName::HalfCheetah) => {
                Physics { solver_iterations: CHEETAH_SOLVER_ITERATIONS, ..physics }
            }
            _ => physics,
        }
    }
}
