"""Every quantity spacehil.Model exposes equals what `spacehil model` prints for the same
configuration (the CLI's JSON is parsed from text, so it is an independent path through the
process boundary); ID and FD, which the CLI does not print, are checked against the CLI's M and
C_qv through eq. 4. Shapes are the documented ones."""
import numpy as np
import pytest

import spacehil
from conftest import cli_json, scenario_path

DH_SCENARIO = """robot:
  name: planar3_dh
  dh:
    convention: standard
    inertia_frame: dh_link
    rows:
      - {a_m: 0.5, alpha_deg: 0, d_m: 0, mass_kg: 3, com_m: [-0.25, 0, 0],
         inertia_kgm2: [0.001, 0.0625, 0.0635], position_limits_rad: [-3, 3],
         velocity_limit_rad_s: 2, torque_limit_Nm: 50}
      - {a_m: 0.4, alpha_deg: 90, d_m: 0.1, mass_kg: 2, com_m: [-0.2, 0, 0],
         inertia_kgm2: [0.001, 0.02666666666666667, 0.02766666666666667, 0, 0, 0],
         position_limits_rad: [-3, 3], velocity_limit_rad_s: 2, torque_limit_Nm: 50}
      - {a_m: 0.3, alpha_deg: 0, d_m: 0, mass_kg: 1, com_m: [-0.15, 0, 0],
         inertia_kgm2: [[0.001, 0, 0], [0, 0.0075, 0], [0, 0, 0.0085]],
         position_limits_rad: [-3, 3], velocity_limit_rad_s: 2, torque_limit_Nm: 50}
initial:
  theta_deg: [10, 20, 30]
desired:
  r_ee_m: [0.1, 0.2, 0.3]
testbed:
  kind: ideal
"""


def csv(v):
    # repr() is the shortest text that reads back as the same double: the CLI gets our numbers.
    return ",".join(repr(float(x)) for x in v)


# One scenario per file format the C++ side reads: a URDF chain, URDF trees (one with a
# prismatic joint), an MJCF tree; the DH table is test_dh_scenario_from_yaml_text.
SCENARIO_FILES = ["file_arm.yaml", "two_arm_servicer.yaml", "large_spacecraft.yaml",
                  "mjcf_servicer.yaml"]
N_CONFIGS = len(spacehil.robot_names()) + len(SCENARIO_FILES)


def configurations():
    """(label, model, CLI args selecting the same system)."""
    out = [("builtin " + r, spacehil.model(r), ["--robot", r]) for r in spacehil.robot_names()]
    for name in SCENARIO_FILES:
        p = scenario_path(name)
        out.append((name, spacehil.model(scenario=p), ["--scenario", p]))
    return out


def state(model, seed):
    """A state inside the joint limits, off the default, with the satellite moved and turned."""
    rng = np.random.default_rng(seed)
    lo, hi = model.joint_limits.T
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    mid = 0.5 * (lo + hi)
    theta = mid + 0.4 * (hi - lo) * rng.uniform(-1, 1, model.n)
    return (theta, rng.uniform(-1, 1, model.n) * 0.3, rng.uniform(-2, 2, 3),
            rng.uniform(-0.5, 0.5, 3))


@pytest.fixture(scope="module", params=range(N_CONFIGS), ids=lambda i: "config%d" % i)
def case(request):
    configs = configurations()
    label, model, sel = configs[request.param]
    theta, dtheta, r_s, Theta_s = state(model, 11 + request.param)
    ref = cli_json("model", *sel, "--theta-rad", csv(theta), "--dtheta-rad-s", csv(dtheta),
                   "--r-s", csv(r_s), "--Theta-s-rad", csv(Theta_s))
    return label, model, (theta, dtheta, r_s, Theta_s), ref


def test_configurations_cover_every_source():
    assert len(configurations()) == N_CONFIGS
    assert spacehil.model(scenario=scenario_path("mjcf_servicer.yaml")).n == 7  # arm + array drive


def test_kinematics_and_momentum_equal_cli(case):
    _, m, (theta, _, r_s, Theta_s), ref = case
    n = m.n
    r_ee, R_ee = m.fk(theta, r_s, Theta_s)
    assert r_ee.shape == (3,) and R_ee.shape == (3, 3)
    np.testing.assert_array_equal(r_ee, ref["r_ee_ine"])
    np.testing.assert_array_equal(R_ee, ref["R_ine_ee"])
    r_b, R_b = m.fk_base(theta, r_s, Theta_s)
    np.testing.assert_array_equal(r_b, ref["r_ee_base"])
    np.testing.assert_array_equal(R_b, ref["R_base_ee"])
    for key, shape in [("J_s", (6, 6)), ("J_m", (6, n)), ("J_d", (6, n))]:
        got = getattr(m, key)(theta, r_s, Theta_s)
        assert got.shape == shape, key
        np.testing.assert_array_equal(got, ref[key], err_msg=key)
    for key, shape in [("H2", (6, 6)), ("H3", (6, n))]:
        got = getattr(m, key)(theta, r_s, Theta_s)
        assert got.shape == shape, key
        np.testing.assert_array_equal(got, ref[key], err_msg=key)
    # Every end effector of a tree.
    assert len(ref["end_effectors"]) == m.n_ee
    for k, e in enumerate(ref["end_effectors"]):
        np.testing.assert_array_equal(m.J_d(theta, r_s, Theta_s, ee=k), e["J_d"])
        np.testing.assert_array_equal(m.fk(theta, r_s, Theta_s, ee=k)[0], e["r_ee_ine"])
    assert m.end_effector_names == [e["name"] for e in ref["end_effectors"]]
    assert m.joint_names == ref["joint_names"]


def test_dynamics_equal_cli(case):
    _, m, (theta, dtheta, r_s, Theta_s), ref = case
    n = m.n
    M = m.M(theta, r_s, Theta_s)
    assert M.shape == (6 + n, 6 + n)
    np.testing.assert_array_equal(M, ref["M"])
    v = m.satellite_velocity(theta, dtheta, r_s, Theta_s)
    np.testing.assert_array_equal(v, ref["v_s_omega_s"])
    q_v = np.concatenate([ref["v_s_omega_s"], dtheta])
    C = m.C_qv(theta, q_v, r_s, Theta_s)
    assert C.shape == (6 + n,)
    np.testing.assert_array_equal(C, ref["C_qv"])
    G = m.G_fixed_base(theta)
    assert G.shape == (n,)
    np.testing.assert_array_equal(G, ref["G_fixed_base"])
    # ID and FD against eq. 4 with the CLI's M and C q_v.
    M_cli, C_cli = np.array(ref["M"]), np.array(ref["C_qv"])
    dq_v = np.random.default_rng(3).uniform(-1, 1, 6 + n)
    Q = m.inverse_dynamics(theta, q_v, dq_v, r_s, Theta_s)
    assert Q.shape == (6 + n,)
    scale = np.abs(M_cli).max() + np.abs(C_cli).max()
    np.testing.assert_allclose(Q, M_cli @ dq_v + C_cli, rtol=0, atol=1e-11 * scale)
    Q2 = M_cli @ dq_v + C_cli
    a = m.forward_dynamics(theta, q_v, Q2, r_s, Theta_s)
    np.testing.assert_allclose(a, dq_v, rtol=0, atol=1e-8)


def test_controller_joint_map_is_the_clis():
    # A controller that counts its axes from the flange and flips joints 2, 4, 6.
    p = scenario_path("fri_joint_map.yaml")
    m = spacehil.model(scenario=p)
    ref = cli_json("model", "--scenario", p, "--only", "controller_joint_order,controller_joint_sign")
    np.testing.assert_array_equal(m.controller_joint_order + 1, ref["controller_joint_order"])
    np.testing.assert_array_equal(m.controller_joint_sign, ref["controller_joint_sign"])
    theta = m.theta_default
    wire = m.controller_joint_sign[m.controller_joint_order] * theta[m.controller_joint_order]
    np.testing.assert_array_equal(wire, theta[::-1] * np.array([1, -1, 1, -1, 1, -1, 1]))


def test_report_is_the_cli_json(case):
    _, m, (theta, dtheta, r_s, Theta_s), ref = case
    rep = m.report(theta, dtheta, r_s, Theta_s)
    for key in ref:
        if key.endswith("_source") or key in ("theta_m_deg", "Theta_s_ine_deg"):
            continue
        assert rep[key] == ref[key], key


def test_defaults_are_the_cli_defaults():
    m = spacehil.model("iiwa14")
    ref = cli_json("model")
    np.testing.assert_array_equal(m.theta_default, ref["theta_m_rad"])
    np.testing.assert_array_equal(m.J_d(m.theta_default), ref["J_d"])
    assert m.report() == ref


def test_dh_scenario_from_yaml_text(tmp_path):
    p = tmp_path / "dh.yaml"
    p.write_text(DH_SCENARIO)
    m = spacehil.model(scenario=DH_SCENARIO)  # YAML text, not a path
    assert m.n == 3 and m.name == "planar3_dh"
    theta = np.array([0.3, -0.7, 1.1])
    ref = cli_json("model", "--scenario", p, "--theta-rad", csv(theta))
    np.testing.assert_array_equal(m.J_d(theta), ref["J_d"])
    np.testing.assert_array_equal(m.M(theta), ref["M"])
    np.testing.assert_array_equal(m.G_fixed_base(theta), ref["G_fixed_base"])


def test_batch_calls_equal_single_calls():
    m = spacehil.model("iiwa14")
    rng = np.random.default_rng(5)
    thetas = m.theta_default + rng.uniform(-0.3, 0.3, (17, m.n))
    r_s, Th = np.array([0.1, -0.2, 0.3]), np.array([0.2, 0.1, -0.3])
    Jb = m.J_d_batch(thetas, r_s, Th)
    Mb = m.M_batch(thetas, r_s, Th)
    assert Jb.shape == (17, 6, m.n) and Mb.shape == (17, 6 + m.n, 6 + m.n)
    for i in range(17):
        np.testing.assert_array_equal(Jb[i], m.J_d(thetas[i], r_s, Th))
        np.testing.assert_array_equal(Mb[i], m.M(thetas[i], r_s, Th))
    with pytest.raises(ValueError, match=r"thetas: expected an array of shape \(N, 7\)"):
        m.J_d_batch(np.zeros((3, 6)))


def test_wrong_sizes_are_value_errors():
    m = spacehil.model("iiwa14")
    with pytest.raises(ValueError, match="theta_m: expected 7 values, got 6"):
        m.J_d(np.zeros(6))
    with pytest.raises(ValueError, match="q_v: expected 13 values, got 7"):
        m.C_qv(np.zeros(7), np.zeros(7))
    with pytest.raises(IndexError, match="ee: end effector 1 of 1"):
        m.fk(np.zeros(7), ee=1)
    # The CLI's limit check, with the CLI's message.
    theta = m.theta_default.copy()
    theta[1] = 3.0
    with pytest.raises(spacehil.ModelReportError, match=r"theta_m: joint 2 .* is outside its limits"):
        m.report(theta)
    with pytest.raises(spacehil.ModelError, match="nope"):
        spacehil.model("nope")
