//! The physics plant: the arm as a rapier2d multibody (reduced coordinates: a fixed base, two
//! link bodies, two revolute joints), with the imperfections of [`PlantParams`] around it. This
//! is the only module that sees rapier types; conversions to and from our types live here.
//!
//! - Mass properties come from `twolink-kin` ([`Arm::masses`]): each link body gets its mass, its
//!   centre of mass on its X axis and its inertia about it; no colliders (nothing in the plane
//!   collides in the plant; obstacles are checked on the measured motion by the caller).
//! - No in-plane gravity (the joint axes are vertical).
//! - Joint torques enter as body torques, `τ1 − τ2` on link 1 and `τ2` on link 2 (the reaction of
//!   joint 2 acts on link 1), reset every step.
//! - Viscous friction is rapier's implicit per-DoF joint damping (the default 0.1 is zeroed when
//!   friction is off); Coulomb friction and stiction are rapier's per-DoF dry joint friction, a
//!   velocity constraint whose impulse is bounded by the friction torque: the bound is the
//!   breakaway torque while the joint is at rest and the Coulomb torque while it moves.
//! - Joint angles are the multibody's generalized coordinates and velocities its generalized
//!   velocities (a link's `angvel()` lags by a sub-step).
//! - Sleeping is disabled; [`Plant::step`] advances by `step_s` with `substeps` solver iterations.
//!
//! Time starts at 0 at the start pose, at rest. [`Plant::measured`] is the angle the controller
//! sees (encoder and noise applied), taken once after construction and after every step.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier2d_f64::prelude::{
    IntegrationParameters, MassProperties, MultibodyJointHandle, PhysicsWorld, RevoluteJointBuilder,
    RigidBodyBuilder, RigidBodyHandle,
};
use twolink_kin::{Arm, JointPos, Vector2};

use crate::{Error, PlantParams, Result};

type RVec = rapier2d_f64::math::Vector;

/// The true state of the plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState {
    /// Simulated time since the start, seconds.
    pub t_s: f64,
    /// Joint angles, radians.
    pub q: JointPos,
    /// Joint velocities, rad/s.
    pub qd: Vector2,
}

/// What the actuators did during one step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Actuation {
    /// The command after the drive's clamp (equal to the input without a drive).
    pub command: [f64; 2],
    /// Motor current during the step, amperes (0 without a drive).
    pub current_a: [f64; 2],
    /// The motor torque at each joint during the step, N·m (friction not included).
    pub torque_nm: Vector2,
}

/// The simulated arm. Build with [`Plant::new`]; advance with [`Plant::step`].
///
/// ```
/// use twolink_kin::{Arm, JointPos};
/// use twolink_sim::{Plant, PlantParams};
///
/// let arm = Arm::sim();
/// let mut plant = Plant::new(&arm, &PlantParams::ideal(), JointPos::ZERO).unwrap();
/// // 1 N·m on joint 2 alone for 10 ms from rest: q̈ = M⁻¹·τ at the start
/// let qdd0 = arm.forward_dynamics(JointPos::ZERO, Default::default(), [0.0, 1.0].into());
/// for _ in 0..10 {
///     plant.step([0.0, 1.0]);
/// }
/// let s = plant.state();
/// assert!((s.t_s - 0.01).abs() < 1e-12);
/// assert!((s.qd.y - qdd0.y * 0.01).abs() < 1e-3 * qdd0.y.abs() * 0.01);
/// ```
pub struct Plant {
    params: PlantParams,
    world: PhysicsWorld,
    links: [RigidBodyHandle; 2],
    joint2: MultibodyJointHandle,
    /// Index of each link in the multibody (0 is the base).
    link_ids: [usize; 2],
    /// Index of each joint in the multibody's generalized coordinates.
    dofs: [usize; 2],
    start: JointPos,
    current_a: [f64; 2],
    rng: ChaCha8Rng,
    state: PlantState,
    measured: JointPos,
    steps: u64,
}

impl std::fmt::Debug for Plant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Plant")
            .field("params", &self.params)
            .field("start", &self.start)
            .field("state", &self.state)
            .field("measured", &self.measured)
            .finish_non_exhaustive()
    }
}

fn rvec(x: f64, y: f64) -> RVec {
    RVec::new(x, y)
}

impl Plant {
    /// The arm at rest at `start`, with the parameters' imperfections.
    ///
    /// # Errors
    /// [`PlantParams::validate`]'s errors, or [`Error::Start`] if `start` is not finite or
    /// beyond the arm's joint limits.
    pub fn new(arm: &Arm, params: &PlantParams, start: JointPos) -> Result<Plant> {
        params.validate()?;
        arm.check_limits(start)?;
        let mut world = PhysicsWorld::new();
        world.gravity = rvec(0.0, 0.0);
        world.integration_parameters = IntegrationParameters {
            dt: params.step_s,
            num_solver_iterations: params.substeps,
            ..Default::default()
        };

        let base = world.insert_body(RigidBodyBuilder::fixed());
        let masses = arm.masses();
        let link = |i: usize| {
            let m = masses[i];
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(MassProperties::new(
                    rvec(m.com_m, 0.0),
                    m.mass_kg,
                    m.inertia_kg_m2,
                ))
                .angular_damping(0.0)
                .linear_damping(0.0)
                .can_sleep(false)
        };
        let link1 = world.insert_body(link(0));
        let link2 = world.insert_body(link(1));
        let joint1 = RevoluteJointBuilder::new().local_anchor1(rvec(0.0, 0.0)).local_anchor2(rvec(0.0, 0.0));
        let joint2 =
            RevoluteJointBuilder::new().local_anchor1(rvec(arm.a1(), 0.0)).local_anchor2(rvec(0.0, 0.0));
        let j1 = world.insert_multibody_joint(base, link1, joint1);
        let j2 = world.insert_multibody_joint(link1, link2, joint2);
        let (Some(j1), Some(joint2)) = (j1, j2) else {
            unreachable!("a chain base → link 1 → link 2 is a valid multibody");
        };

        let mut plant = Plant {
            params: *params,
            world,
            links: [link1, link2],
            joint2,
            link_ids: [1, 2],
            dofs: [0, 1],
            start,
            current_a: [0.0; 2],
            rng: ChaCha8Rng::seed_from_u64(params.noise.map_or(0, |n| n.seed)),
            state: PlantState { t_s: 0.0, q: start, qd: Vector2::zeros() },
            measured: start,
            steps: 0,
        };
        plant.configure(start, [j1, joint2]);
        plant.measured = plant.measure(start);
        Ok(plant)
    }

    /// Sets the joint coordinates to `start`, the damping, the rotor inertia and the friction.
    fn configure(&mut self, start: JointPos, joints: [MultibodyJointHandle; 2]) {
        let params = self.params;
        let world = &mut self.world;
        self.link_ids = joints.map(|h| world.multibody_joints.get(h).expect("joints were just inserted").1);
        let (mb, _) = world.multibody_joints.get_mut(self.joint2).expect("joint 2 exists");
        // the root's type (fixed) is settled here, which fixes the generalized coordinates
        mb.forward_kinematics(&world.bodies, true);
        self.dofs =
            self.link_ids.map(|l| mb.link(l).expect("a joint's link is in its multibody").assembly_id());
        let dofs = self.dofs;
        let mut disp = [0.0; 2];
        disp[dofs[0]] = start.q1;
        disp[dofs[1]] = start.q2;
        mb.apply_displacements(&disp);
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
        for (j, &dof) in dofs.iter().enumerate() {
            mb.damping_mut()[dof] = params.friction.map_or(0.0, |f| f.viscous_nm_s_rad[j]);
            mb.armature_mut()[dof] = params.drive.map_or(0.0, |d| d.rotor_inertia_kg_m2[j]);
            mb.frictions_mut()[dof] = params.friction.map_or(0.0, |f| f.breakaway_nm[j]);
        }
    }

    /// The parameters.
    pub fn params(&self) -> &PlantParams {
        &self.params
    }

    /// The start pose (where the encoders were zeroed).
    pub fn start(&self) -> JointPos {
        self.start
    }

    /// The true state: time, joint angles and velocities.
    pub fn state(&self) -> PlantState {
        self.state
    }

    /// The joint angles the controller sees: the encoder reading (start + counts·resolution) of
    /// the angle plus noise, as of the last step.
    pub fn measured(&self) -> JointPos {
        self.measured
    }

    /// Number of steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The joint torques one unit of command produces at steady state below the limit, N·m (1
    /// without a drive).
    pub fn torque_per_unit_nm(&self) -> [f64; 2] {
        self.params.torque_per_command_nm()
    }

    /// Advances the plant by one step with `command` held for the whole step: joint torques in
    /// N·m without a drive, controller units with one. Returns what the actuators did.
    ///
    /// # Errors
    /// [`Error::Diverged`] if the state becomes non-finite (e.g. a NaN command); the plant is then
    /// unusable.
    pub fn step(&mut self, command: [f64; 2]) -> Result<Actuation> {
        let dt = self.params.step_s;
        let act = match &self.params.drive {
            None => Actuation { command, current_a: [0.0; 2], torque_nm: Vector2::from(command) },
            Some(d) => {
                let alpha = if d.current_time_constant_s > 0.0 {
                    1.0 - (-dt / d.current_time_constant_s).exp()
                } else {
                    1.0
                };
                let mut out = Actuation::default();
                for (j, c) in command.iter().enumerate() {
                    let u = c.clamp(-d.command_limit, d.command_limit);
                    let setpoint_a = u * d.volts_per_unit * d.amps_per_volt[j];
                    self.current_a[j] += alpha * (setpoint_a - self.current_a[j]);
                    out.command[j] = u;
                    out.current_a[j] = self.current_a[j];
                    out.torque_nm[j] = self.current_a[j] * d.torque_per_amp_nm[j];
                }
                out
            }
        };
        if !(act.torque_nm.x.is_finite() && act.torque_nm.y.is_finite()) {
            return Err(Error::Diverged { t_s: self.state.t_s, what: "the joint torque" });
        }

        let world = &mut self.world;
        if let Some(f) = &self.params.friction {
            let (mb, _) = world.multibody_joints.get_mut(self.joint2).expect("joint 2 exists");
            for (j, &dof) in self.dofs.iter().enumerate() {
                let at_rest = self.state.qd[j].abs() <= f.stick_velocity_rad_s;
                mb.frictions_mut()[dof] = if at_rest { f.breakaway_nm[j] } else { f.coulomb_nm[j] };
            }
        }
        let tau = act.torque_nm;
        for (i, torque) in [tau.x - tau.y, tau.y].into_iter().enumerate() {
            let body = &mut world.bodies[self.links[i]];
            body.reset_torques(false);
            body.add_torque(torque, true);
        }
        world.step();

        let (mb, _) = world.multibody_joints.get(self.joint2).expect("joint 2 exists");
        let coord = |link_id: usize| mb.link(link_id).map_or(f64::NAN, |l| l.joint().coords()[2]);
        let v = mb.generalized_velocity();
        let q = JointPos::new(coord(self.link_ids[0]), coord(self.link_ids[1]));
        let qd = Vector2::new(v[self.dofs[0]], v[self.dofs[1]]);
        self.steps += 1;
        let t_s = self.steps as f64 * dt;
        if !(q.is_finite() && qd.x.is_finite() && qd.y.is_finite()) {
            return Err(Error::Diverged { t_s, what: "the joint state" });
        }
        self.state = PlantState { t_s, q, qd };
        self.measured = self.measure(q);
        Ok(act)
    }

    /// The encoder reading of `q` (with noise, advancing the noise generator).
    fn measure(&mut self, q: JointPos) -> JointPos {
        let mut seen = q;
        if let Some(n) = self.params.noise {
            let z = gaussian_pair(&mut self.rng);
            seen = JointPos::new(q.q1 + n.std_rad[0] * z[0], q.q2 + n.std_rad[1] * z[1]);
        }
        match self.params.encoder {
            None => seen,
            Some(e) => {
                let res = e.resolution_rad();
                let read = |j: usize| {
                    let counts = ((seen[j] - self.start[j]) / res[j]).round();
                    self.start[j] + counts * res[j]
                };
                JointPos::new(read(0), read(1))
            }
        }
    }
}

/// Two independent standard normal numbers (Box–Muller).
fn gaussian_pair(rng: &mut ChaCha8Rng) -> [f64; 2] {
    // u1 in (0, 1] so that ln(u1) is finite
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    [r * c, r * s]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_muller_gives_unit_normals() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 20_000;
        let xs: Vec<f64> = (0..n / 2).flat_map(|_| gaussian_pair(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let within_1 = xs.iter().filter(|x| x.abs() < 1.0).count() as f64 / n as f64;
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var - 1.0).abs() < 0.03, "{var}");
        assert!((within_1 - 0.6827).abs() < 0.01, "{within_1}");
    }
}
