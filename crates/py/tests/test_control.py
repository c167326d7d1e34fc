"""twolink.Pid against a numpy model of the discrete 2-DOF PID, and step_metrics against a
first-order response with known times."""

import numpy as np
import pytest

import twolink


def pid_model(p, i, d, n, ts, r, y, lo=-np.inf, hi=np.inf):
    """Forward-Euler 2-DOF PID, b = c = 1: u = sat(P·e + x_i + N·(D·e − x_f)); x_i += Ts·I·e;
    x_f += Ts·N·(D·e − x_f)."""
    xi = xf = 0.0
    out = []
    for rk, yk in zip(r, y):
        e = rk - yk
        dterm = n * (d * e - xf)
        out.append(np.clip(p * e + xi + dterm, lo, hi))
        xi += ts * i * e
        xf += ts * dterm
    return np.array(out)


def test_pid_matches_the_numpy_model():
    rng = np.random.default_rng(6)
    r, y = rng.normal(size=300), rng.normal(size=300)
    for joint in (0, 1):
        pid = twolink.Pid.preset("sim", joint)
        k = pid.params
        got = pid.steps(r, y)
        want = pid_model(k["p"], k["i"], k["d"], k["n"], pid.sample_time_s, r, y)
        np.testing.assert_allclose(got["u"], want, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(got["p"] + got["i"] + got["d"], got["u"], atol=1e-12)
    lab = twolink.Pid.preset("lab", 0)
    assert (lab.params["p"], lab.params["i"], lab.params["d"]) == (39.5, 0.5, 1.2)
    assert (lab.params["output_min"], lab.params["output_max"]) == (-3.14, 3.14)
    out = lab.steps(np.full(50, 1.0), np.zeros(50))
    assert np.all(out["u"] <= 3.14) and out["saturated"][0]
    np.testing.assert_allclose(out["u"], pid_model(39.5, 0.5, 1.2, 100, 0.001, np.ones(50), np.zeros(50), -3.14, 3.14))


def test_pid_step_state_and_reset():
    pid = twolink.Pid(2.0, 0.0, sample_time_s=0.01)
    assert pid.step(1.0, 0.25) == {"u": 1.5, "p": 1.5, "i": 0.0, "d": 0.0, "saturated": False}
    pi = twolink.Pid(1.0, 10.0)
    pi.step(1.0, 0.0)
    assert pi.state["integrator"] == pytest.approx(0.01)
    pi.reset()
    assert pi.state == {"integrator": 0.0, "filter": 0.0}
    pi.set_state(0.5, 0.0)
    assert pi.step(0.0, 0.0)["u"] == 0.5
    sat = twolink.Pid(10.0, 0.0, output_limits=(-1.0, 1.0))
    assert sat.step(1.0, 0.0) == {"u": 1.0, "p": 10.0, "i": 0.0, "d": 0.0, "saturated": True}
    with pytest.raises(twolink.ParameterError, match="unstable"):
        twolink.Pid(1.0, 0.0, 1.0, n=5000.0)
    with pytest.raises(ValueError, match="joint: expected 0 \\(joint 1\\) or 1"):
        twolink.Pid.preset("sim", 2)
    with pytest.raises(ValueError, match="anti_windup: unknown variant"):
        twolink.Pid(anti_windup="magic")


def test_step_metrics_of_a_first_order_response():
    t = np.arange(10_001) * 1e-3
    y = 2.0 - (1.0 - np.exp(-t))  # steps down 2 → 1
    m = twolink.step_metrics(t, y, target=1.0, initial=2.0)
    assert m["overshoot_pct"] == 0.0 and m["peak_time_s"] is None
    assert m["rise_time_s"] == pytest.approx(np.log(9), abs=1e-6)
    assert m["settling_time_2pct_s"] == pytest.approx(np.log(50), abs=1e-6)
    assert m["settling_time_1pct_s"] == pytest.approx(np.log(100), abs=1e-6)
    assert m["steady_state_error"] == pytest.approx(1.0 - y[-1])
    # an underdamped response: overshoot by numpy
    z = 1 - np.exp(-t) * np.cos(4 * t)
    m = twolink.step_metrics(t, z, target=1.0)
    assert m["overshoot_pct"] == pytest.approx(100 * (z.max() - 1), rel=1e-9)
    assert m["peak_time_s"] == pytest.approx(t[np.argmax(z)])
    with pytest.raises(twolink.ParameterError, match="no step to measure"):
        twolink.step_metrics(t, z, target=0.0)
    with pytest.raises(twolink.ParameterError, match="times but"):
        twolink.step_metrics(t, z[:10], target=1.0)
