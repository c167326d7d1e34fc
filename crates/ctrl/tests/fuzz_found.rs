//! Found by fuzzing (`fuzz/fuzz_targets/control.rs`, docs/fuzzing.md).

use crate::common::*;
use twolink_ctrl::quintic::{self};
use twolink_ctrl::{Discretization, Error, Pid, PidParams, Profile, Timing, Trajectory, TrajectorySpec};
use twolink_kin::param::ParamError;
use twolink_kin::{JointPos, Vector2};

#[test]
fn distance_timing_with_a_repeated_goal_has_no_negative_duration() {
    // the prefix sums of the first two segments rounded past duration_s: the last segment, which
    // does not move, lasted −1.8e-15 s
    let a = JointPos::new(-1.926261861146633, 0.4963509033047458);
    let b = JointPos::new(0.3723990394250553, -1.926261861146633);
    let path = [JointPos::ZERO, a, b, b];
    let traj = Trajectory::new(&path, &spec(Profile::Quintic, Timing::Distance)).unwrap();
    let d = traj.segment_durations_s();
    assert!(d.iter().all(|&t| t >= 0.0), "{d:?}");
    assert_eq!(d[2], 0.0);
    assert_eq!(traj.motion_end_s(), 10.0);
    assert!(traj.segments().windows(2).all(|w| w[0].end_s == w[1].start_s));
}

#[test]
fn quintic_ends_are_exact_however_short_the_segment() {
    // T² underflows to 0: q̈ was 0/0 = NaN at t = 0 for a joint that does not move, ∞·0 for one
    // that does
    let still = [JointPos::new(0.0, -1.0); 5];
    let s = TrajectorySpec { duration_s: 1e-300, rate_hz: 1.26e-321, ..TrajectorySpec::default() };
    let traj = Trajectory::new(&still, &s).unwrap();
    let r = traj.sample(0.0);
    assert_eq!((r.q, r.qd, r.qdd), (still[0], Vector2::zeros(), Vector2::zeros()));
    for (t, q) in [(0.0, 0.0), (1e-200, 1.0)] {
        let e = quintic::rest_to_rest(0.0, 1.0, 1e-200, t);
        assert_eq!((e.q, e.qd, e.qdd), (q, 0.0, 0.0));
    }
}

#[test]
fn segments_without_representable_motion_are_rejected() {
    let path = [JointPos::ZERO, JointPos::new(1.0, 0.0)];
    // 5e-324 s / 2 rounds to 0 s for a segment that moves 1 rad
    let s = TrajectorySpec { duration_s: 5e-324, ..TrajectorySpec::default() };
    let e = Trajectory::new(&path, &s).unwrap_err();
    assert!(
        matches!(&e, Error::Param(ParamError::Invalid { field, .. }) if field == "trajectory.duration_s"),
        "{e}"
    );
    assert!(
        e.to_string().contains("segment 0 from (0.000000, 0.000000) rad to (1.000000, 0.000000) rad"),
        "{e}"
    );
    // waypoints 1e308 rad apart: Δq overflows
    let far = [JointPos::new(-1e308, 0.0), JointPos::new(1e308, 0.0)];
    assert!(Trajectory::new(&far, &spec(Profile::Linear, Timing::Equal)).is_err());
    // short but representable is fine
    let s = TrajectorySpec { duration_s: 1e-9, ..TrajectorySpec::default() };
    assert!(Trajectory::new(&path, &s).is_ok());
}

#[test]
fn the_table_ends_on_the_goal_even_when_its_row_count_rounds_down() {
    let path = [JointPos::ZERO, JointPos::new(1.0, -0.5)];
    // duration · rate = 1e-10 counted as 0: a single row, the start
    let s = TrajectorySpec { duration_s: 1e-13, ..TrajectorySpec::default() };
    let table = Trajectory::new(&path, &s).unwrap().table();
    assert_eq!(table.len(), 2);
    assert_eq!((table.rows()[0].q, table.rows()[1].q), (path[0], path[1]));
    // 1000.0000001 rows counted as 1000: the last row at 1 s was still moving under equal timing
    let s = TrajectorySpec { duration_s: 1.0000000001, ..spec(Profile::Quintic, Timing::Equal) };
    let table = Trajectory::new(&path, &s).unwrap().table();
    assert_eq!(table.len(), 1001);
    let last = table.rows()[1000];
    assert_eq!((last.t_s, last.q, last.qd), (1.0000000001, path[1], Vector2::zeros()));
}

#[test]
fn pid_output_is_the_saturated_sum_of_the_terms_it_reports() {
    // integrator 1 + (−1) = 0 and a derivative of −1e-20: the sum used to be taken as
    // (−1e-20 + 1) − 1 = 0, "unsaturated", although p + i + d = −1e-20 is below the limit 0
    let k = PidParams {
        p: 0.0,
        i: 1.0,
        d: 0.0,
        n: 1.0,
        integrator_method: Discretization::BackwardEuler,
        integrator_ic: 1.0,
        filter_ic: 1e-20,
        output_min: 0.0,
        output_max: 10.0,
        ..PidParams::default()
    };
    let o = Pid::new(k, 1.0).unwrap().step(0.0, 1.0);
    assert_eq!((o.i, o.d), (0.0, -1e-20));
    assert_eq!((o.u, o.saturated), (0.0, true));
}
