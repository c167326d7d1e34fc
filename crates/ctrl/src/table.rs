//! A trajectory sampled at a fixed rate: the thesis' `finalQ1`/`finalQ2` tables side by side, the
//! `trajectory_<k>.csv` the `plan` binary writes, and the check of every sample against the joint,
//! velocity and acceleration limits.

use std::io::Write;

use twolink_kin::JointLimits;

use crate::error::{Error, Quantity, Result};
use crate::{MotionLimits, Sample};

/// Relative slack of [`Table::check`] against the velocity and acceleration limits, so that a
/// `limits`-timed trajectory that meets a limit exactly is not failed by the last bit of
/// rounding.
pub const LIMIT_SLACK: f64 = 1e-9;

/// A sampled trajectory: one [`Sample`] per row, `t_k = k / rate_hz`. Built by
/// [`crate::Trajectory::table`].
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    rate_hz: f64,
    rows: Vec<Sample>,
}

/// The largest magnitudes over a table, per joint.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Peaks {
    /// `max |q̇ⱼ|`, rad/s.
    pub velocity_rad_s: [f64; 2],
    /// `max |q̈ⱼ|`, rad/s².
    pub acceleration_rad_s2: [f64; 2],
}

impl Table {
    /// The header of [`Table::write_csv`] (SCENE.md's `trajectory_<k>.csv` columns).
    pub const CSV_HEADER: &'static str = "t_s,q1_rad,qd1_rad_s,qdd1_rad_s2,q2_rad,qd2_rad_s,qdd2_rad_s2";

    pub(crate) fn from_rows(rate_hz: f64, rows: Vec<Sample>) -> Self {
        Self { rate_hz, rows }
    }

    /// The rows, in time order.
    pub fn rows(&self) -> &[Sample] {
        &self.rows
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True when there are no rows (never for a table of a [`crate::Trajectory`]).
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The sample rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// One joint's table as the thesis lays it out (`finalQ1`, `finalQ2`): rows `[t, q, q̇, q̈]`.
    ///
    /// # Panics
    /// If `joint` is not 0 or 1.
    pub fn joint(&self, joint: usize) -> Vec<[f64; 4]> {
        assert!(joint < 2, "joint index {joint} out of range (0 or 1)");
        self.rows.iter().map(|s| [s.t_s, s.q[joint], s.qd[joint], s.qdd[joint]]).collect()
    }

    /// Writes the table as CSV: [`Table::CSV_HEADER`], then one line per row. Numbers use Rust's
    /// shortest round-trip form, so reading them back gives the same `f64`s.
    ///
    /// # Errors
    /// Any error of the writer.
    ///
    /// # Examples
    /// ```
    /// use twolink_ctrl::{Trajectory, TrajectorySpec};
    /// use twolink_kin::JointPos;
    /// let spec = TrajectorySpec { duration_s: 1.0, rate_hz: 2.0, ..TrajectorySpec::default() };
    /// let traj = Trajectory::new(&[JointPos::new(0.0, 0.0), JointPos::new(1.0, 2.0)], &spec).unwrap();
    /// let mut csv = Vec::new();
    /// traj.table().write_csv(&mut csv).unwrap();
    /// let text = String::from_utf8(csv).unwrap();
    /// let lines: Vec<&str> = text.lines().collect();
    /// assert_eq!(lines[0], "t_s,q1_rad,qd1_rad_s,qdd1_rad_s2,q2_rad,qd2_rad_s,qdd2_rad_s2");
    /// assert_eq!(lines[1], "0,0,0,0,0,0,0");
    /// assert_eq!(lines[3], "1,1,0,0,2,0,0"); // t = 1 s: the goal at rest
    /// ```
    pub fn write_csv<W: Write>(&self, w: W) -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(w);
        writeln!(w, "{}", Self::CSV_HEADER)?;
        for s in &self.rows {
            Self::write_row(&mut w, s)?;
            writeln!(w)?;
        }
        w.flush()
    }

    /// Writes one row's [`Table::CSV_HEADER`] columns, comma-separated, without the line end:
    /// the one formatting of a reference row (the plan pipeline appends the run's columns).
    ///
    /// # Errors
    /// Any error of the writer.
    pub fn write_row<W: Write>(mut w: W, s: &Sample) -> std::io::Result<()> {
        write!(w, "{},{},{},{},{},{},{}", s.t_s, s.q.q1, s.qd.x, s.qdd.x, s.q.q2, s.qd.y, s.qdd.y)
    }

    /// The largest `|q̇ⱼ|` and `|q̈ⱼ|` over the rows.
    pub fn peaks(&self) -> Peaks {
        let mut p = Peaks::default();
        for s in &self.rows {
            for j in 0..2 {
                p.velocity_rad_s[j] = p.velocity_rad_s[j].max(s.qd[j].abs());
                p.acceleration_rad_s2[j] = p.acceleration_rad_s2[j].max(s.qdd[j].abs());
            }
        }
        p
    }

    /// Checks every row: both angles inside `joints` (inclusive, with 1e-12 rad of slack), and
    /// `|q̇ⱼ|`, `|q̈ⱼ|` within `motion` (relative slack [`LIMIT_SLACK`]). Non-finite values fail.
    ///
    /// # Errors
    /// [`Error::SampleBeyondLimits`] for the first row and quantity that fails (position before
    /// velocity before acceleration, joint 1 before joint 2).
    ///
    /// # Examples
    /// ```
    /// use twolink_ctrl::{MotionLimits, Trajectory, TrajectorySpec};
    /// use twolink_kin::{JointLimits, JointPos};
    /// let traj = Trajectory::new(&[JointPos::new(0.0, 0.0), JointPos::new(1.0, 0.0)], &TrajectorySpec::default()).unwrap();
    /// let table = traj.table();
    /// assert!(table.check(&JointLimits::thesis(), &MotionLimits::NONE).is_ok());
    /// // 1 rad in 5 s peaks at 15/(8·5) = 0.375 rad/s
    /// let slow = MotionLimits { max_velocity_rad_s: [0.3, 1.0], ..MotionLimits::NONE };
    /// assert!(table.check(&JointLimits::thesis(), &slow).is_err());
    /// ```
    pub fn check(&self, joints: &JointLimits, motion: &MotionLimits) -> Result<()> {
        for s in &self.rows {
            for j in 0..2 {
                let [lo, hi] = joints.joint(j);
                let q = s.q[j];
                if !(q >= lo - 1e-12 && q <= hi + 1e-12) {
                    let limit = if q < lo { lo } else { hi };
                    return Err(Error::SampleBeyondLimits {
                        t_s: s.t_s,
                        joint: j,
                        quantity: Quantity::Position,
                        value: q,
                        limit,
                    });
                }
            }
            for (quantity, values, limits) in [
                (Quantity::Velocity, s.qd, motion.max_velocity_rad_s),
                (Quantity::Acceleration, s.qdd, motion.max_acceleration_rad_s2),
            ] {
                for j in 0..2 {
                    let v = values[j];
                    let within = v.abs() <= limits[j] * (1.0 + LIMIT_SLACK); // false for NaN
                    if !within {
                        return Err(Error::SampleBeyondLimits {
                            t_s: s.t_s,
                            joint: j,
                            quantity,
                            value: v,
                            limit: limits[j],
                        });
                    }
                }
            }
        }
        Ok(())
    }
}
