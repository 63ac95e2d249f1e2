"""The loop's parts from Python: a control law written in numpy (eqs. 9-11 on the plant's J_d)
on the ideal test-bed converges on the paper's scenario as the closed form says (exp(-K t)), and
a Python loop over the C++ controller reproduces `spacehil.run` exactly."""
import numpy as np
import pytest

import spacehil
from conftest import scenario_path


def rotation_vector(R):
    """Axis * angle of R (inertial axes); an independent numpy formula."""
    angle = np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w * (0.5 / np.sinc(angle / np.pi)) if angle > 1e-12 else 0.5 * w


def test_numpy_control_law_converges_on_the_paper_scenario():
    sc = spacehil.Scenario.paper()
    sc.testbed_kind = "ideal"
    K = 1.0  # the paper's gain (K_v = K_omega = 1 / s)
    np.testing.assert_array_equal(sc.K_v, [K] * 3)
    robot = spacehil.testbed(sc)
    assert robot.name == "ideal"
    plant = spacehil.ModelPlant(sc)
    r_des, R_des = sc.r_ee_desired_ine, sc.R_ine_ee_desired
    dt, T = 0.002, 10.0
    st = robot.read()
    plant.reset(st["theta_measured"])
    errors = []
    for k in range(int(round(T / dt)) + 1):
        if k > 0:
            st = robot.read()
            assert plant.update(st["theta_measured"], dt)
        r, R = plant.r_ee_ine(), plant.R_ine_ee()
        e = np.concatenate([r_des - r, rotation_vector(R_des @ R.T)])  # eq. 10 (rotation form)
        errors.append(e)
        twist = K * e
        J = plant.J_d()                                  # eq. 8, inertial frame
        dtheta = J.T @ np.linalg.solve(J @ J.T, twist)   # eqs. 9, 11
        robot.write(dtheta)
        robot.advance(dt)
    errors = np.array(errors)
    e0 = np.linalg.norm(errors[0, :3])
    assert e0 > 0.05  # the paper's target is tens of cm away
    # Closed form of the discrete loop: e_{k+1} = (1 - K dt) e_k to first order.
    for t in (1.0, 3.0, 5.0):
        k = int(round(t / dt))
        ratio = np.linalg.norm(errors[k, :3]) / e0
        assert ratio == pytest.approx((1 - K * dt) ** k, rel=0.05), t
        ratio_w = np.linalg.norm(errors[k, 3:]) / np.linalg.norm(errors[0, 3:])
        assert ratio_w == pytest.approx((1 - K * dt) ** k, rel=0.05), t
    assert np.linalg.norm(errors[-1, :3]) < 1e-4         # m
    assert np.linalg.norm(errors[-1, 3:]) < 1e-4         # rad
    # The satellite moved (the reaction the law compensates through J_d).
    assert np.linalg.norm(plant.r_s_ine - sc.r_s_initial_ine) > 1e-3


@pytest.mark.parametrize("scenario,duration", [("ideal.yaml", 1.0), ("two_arm_hil.yaml", 0.3)])
def test_python_loop_over_the_cpp_parts_equals_run(tmp_path, scenario, duration):
    # two_arm_hil: one arm on the MuJoCo test-bed, the other ideal (hardware_arm), two targets.
    sc = spacehil.Scenario.load(scenario_path(scenario))
    sc.duration = duration
    s = spacehil.run(sc, out=tmp_path)
    log = spacehil.read_log(s["log_path"])
    robot = spacehil.testbed(sc)
    plant = spacehil.ModelPlant(sc)
    law = spacehil.Controller(sc)
    dt = sc.control_period
    st = robot.read()
    plant.reset(st["theta_measured"])
    t_prev = st["t"]
    n_cycles = int(s["cycles"])
    for k in range(n_cycles + 1):
        if k > 0:
            st = robot.read()
            assert plant.update(st["theta_measured"], st["t"] - t_prev)
            t_prev = st["t"]
        dtheta = law.step(plant, st["theta_measured"], dt)
        if k in (0, n_cycles // 2, n_cycles):
            np.testing.assert_array_equal(st["theta_measured"], log["theta_measured"][k])
            if scenario == "ideal.yaml":
                np.testing.assert_array_equal(plant.r_ee_ine(), log["r_ee_ine"][k])
            np.testing.assert_array_equal(plant.r_s_ine, log["r_s_ine"][k])
            np.testing.assert_array_equal(dtheta, log["dtheta_desired"][k])
        robot.write(dtheta)
        if k < n_cycles:
            robot.advance(dt)
    if scenario == "ideal.yaml":
        r_des = sc.r_ee_desired_ine
        assert np.linalg.norm(r_des - plant.r_ee_ine()) == s["final_position_error"]


def test_mujoco_testbed_reads_and_writes():
    sc = spacehil.Scenario.paper()
    robot = spacehil.testbed(sc, kind="mujoco")
    assert robot.name == "mujoco" and robot.n == 7
    st = robot.read()
    assert st["theta_measured"].shape == (7,) and st["tau_measured"].shape == (7,)
    np.testing.assert_allclose(st["theta_measured"], sc.theta_initial, atol=1e-6)
    w = np.zeros(7)
    w[0] = 0.1  # rad/s on joint 1
    for _ in range(200):
        robot.write(w)
        robot.advance(0.001)
    st2 = robot.read()
    # The servo follows the commanded velocity: 0.2 s at 0.1 rad/s, less its lag.
    assert st2["theta_measured"][0] - st["theta_measured"][0] == pytest.approx(0.02, abs=2e-3)
    assert st2["t"] == pytest.approx(0.2)
    # Holding the arm in gravity takes torque on the shoulder.
    assert abs(st2["tau_measured"][1]) > 1.0
    with pytest.raises(ValueError, match="dtheta_desired: expected 7 values, got 3"):
        robot.write(np.zeros(3))


def test_controller_update_from_arrays_equals_step():
    sc = spacehil.Scenario.paper()
    plant = spacehil.ModelPlant(sc)
    plant.reset(sc.theta_initial)
    a, b = spacehil.Controller(sc), spacehil.Controller(sc)
    w1 = a.step(plant, sc.theta_initial, sc.control_period)
    w2 = b.update(plant.J_d(), plant.r_ee_ine(), plant.R_ine_ee(), sc.theta_initial,
                  sc.control_period)
    np.testing.assert_array_equal(w1, w2)
    assert w1.shape == (7,) and np.linalg.norm(w1) > 0
    last = a.last
    assert last["valid"] and last["error"].shape == (6,)
    # eq. 10 at K = 1: the desired twist is the pose error (no integral or derivative terms).
    np.testing.assert_allclose(last["twist_desired"], last["error"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(last["error"][:3], sc.r_ee_desired_ine - plant.r_ee_ine(),
                               rtol=0, atol=1e-15)
