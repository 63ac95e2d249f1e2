"""Every end effector of a multi-arm run in the log, the validation and the report.

scenarios/two_arm_servicer.yaml (two 7-joint arms and three appendage joints on one
spacecraft) is run for a few seconds with the spacehil binary built here. Both pose errors must
decay like exp(-t) (K = 1, the paper's convergence); each logged end effector's pose is
recomputed from the logged joints and satellite pose by forward kinematics of the URDF itself,
written here with numpy from the file's <joint> and <inertial> elements (independent of
spacehil's URDF import and kinematics); `spacehil validate` must report both end effectors and
`spacehil report` draw figures for each.
"""
import json
import os
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

import h5py
import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("SPACEHIL_CLI", "spacehil")
SCENARIO = os.path.join(REPO, "scenarios", "two_arm_servicer.yaml")
URDF = os.path.join(REPO, "scenarios", "robots", "two_arm_servicer.urdf")


def rot(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def rpy(r, p, y):  # URDF: R = Rz(y) Ry(p) Rx(r)
    return rot([0, 0, 1], y) @ rot([0, 1, 0], p) @ rot([1, 0, 0], r)


def zyx(theta):  # spacehil's ZYX angles [psi_z, theta_y, phi_x]
    return rot([0, 0, 1], theta[0]) @ rot([0, 1, 0], theta[1]) @ rot([1, 0, 0], theta[2])


def transform(R, p):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def floats(text, default):
    return [float(x) for x in text.split()] if text else default


class Urdf:
    """The tree of a URDF whose root link is the spacecraft, as the file states it."""

    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.links = {l.get("name"): l for l in root.findall("link")}
        self.joints = root.findall("joint")
        children = {j.find("child").get("link") for j in self.joints}
        (self.root,) = [n for n in self.links if n not in children]
        # Movable joints depth first, a link's children in the order of their joints in the file
        # (docs/conventions.md): the order of the joint vector.
        self.movable = []
        self._order(self.root)

    def _order(self, link):
        for j in self.joints:
            if j.find("parent").get("link") == link:
                if j.get("type") != "fixed":
                    self.movable.append(j.get("name"))
                self._order(j.find("child").get("link"))

    def poses(self, q):
        """Link frames in the root frame for joint values q (movable joints' order)."""
        value = dict(zip(self.movable, q))
        T = {self.root: np.eye(4)}
        pending = list(self.joints)
        while pending:
            for j in list(pending):
                parent, child = j.find("parent").get("link"), j.find("child").get("link")
                if parent not in T:
                    continue
                o = j.find("origin")
                xyz = floats(o.get("xyz") if o is not None else "", [0, 0, 0])
                r = floats(o.get("rpy") if o is not None else "", [0, 0, 0])
                ax = j.find("axis")
                axis = floats(ax.get("xyz") if ax is not None else "", [1, 0, 0])
                motion = np.eye(4)
                if j.get("type") in ("revolute", "continuous"):
                    motion = transform(rot(axis, value[j.get("name")]), np.zeros(3))
                elif j.get("type") == "prismatic":
                    motion = transform(np.eye(3), value[j.get("name")] * np.asarray(axis))
                T[child] = T[parent] @ transform(rpy(*r), xyz) @ motion
                pending.remove(j)
        return T

    def spacecraft_com(self):
        """CoM of the root link and every link welded to it (fixed joints), root frame."""
        T = self.poses(np.zeros(len(self.movable)))
        welded, grew = {self.root}, True
        while grew:
            grew = False
            for j in self.joints:
                c = j.find("child").get("link")
                if j.get("type") == "fixed" and j.find("parent").get("link") in welded and c not in welded:
                    welded.add(c)
                    grew = True
        m_total, moment = 0.0, np.zeros(3)
        for name in welded:
            inertial = self.links[name].find("inertial")
            if inertial is None:
                continue
            m = float(inertial.find("mass").get("value"))
            o = inertial.find("origin")
            c = floats(o.get("xyz") if o is not None else "", [0, 0, 0])
            m_total += m
            moment += m * (T[name] @ np.array([*c, 1.0]))[:3]
        return moment / m_total


def run(*args):
    r = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        raise AssertionError(f"spacehil {' '.join(args)} exited {r.returncode}:\n{r.stderr}")
    return r


class EveryEndEffector(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="spacehil_ees_")
        cls.out = cls.tmp.name
        run("run", SCENARIO, "--duration", "2", "--out", cls.out, "--quiet")
        cls.log = os.path.join(cls.out, "two_arm_servicer.h5")
        cls.validate = run("validate", cls.log)
        cls.validation = os.path.join(cls.out, "two_arm_servicer.validation.h5")
        cls.report_dir = os.path.join(cls.out, "report")
        run("report", cls.log, "--out", cls.report_dir, "--no-frames", "--quiet")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_logged_poses_are_the_urdf_forward_kinematics_of_the_logged_state(self):
        urdf = Urdf(URDF)
        with h5py.File(self.log, "r") as f:
            names = f.attrs["end_effectors"]
            names = (names.decode() if isinstance(names, bytes) else names).split(",")
            self.assertEqual(names, ["left_tcp", "right_tcp"])
            self.assertEqual(int(f.attrs["n_end_effectors"]), 2)
            theta, r_s, q_s = f["theta_measured"][()], f["r_s_ine"][()], f["q_ine_sat"][()]
            r_ees, Th_ees = f["r_ees_ine"][()], f["Theta_ees_ine"][()]
            r_des, Th_des = f["r_ees_desired_ine"][()], f["Theta_ees_desired_ine"][()]
            r_ee, Th_ee = f["r_ee_ine"][()], f["Theta_ee_ine"][()]
            columns = f["r_ees_ine"].attrs["columns"]
            self.assertEqual(columns.decode() if isinstance(columns, bytes) else columns,
                             "left_tcp_x,left_tcp_y,left_tcp_z,right_tcp_x,right_tcp_y,right_tcp_z")
        self.assertEqual(r_ees.shape, (theta.shape[0], 6))
        self.assertEqual(len(urdf.movable), theta.shape[1])
        com = urdf.spacecraft_com()
        moved = 0.0
        for row in np.linspace(0, theta.shape[0] - 1, 7).astype(int):
            w, x, y, z = q_s[row] / np.linalg.norm(q_s[row])
            R_ine_sat = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
            T_ine_root = transform(R_ine_sat, r_s[row] - R_ine_sat @ com)
            T = urdf.poses(theta[row])
            for k, name in enumerate(names):
                T_ee = T_ine_root @ T[name]
                np.testing.assert_allclose(r_ees[row, 3 * k:3 * k + 3], T_ee[:3, 3], rtol=0,
                                           atol=1e-9, err_msg=f"{name} position, row {row}")
                np.testing.assert_allclose(zyx(Th_ees[row, 3 * k:3 * k + 3]), T_ee[:3, :3], rtol=0,
                                           atol=1e-9, err_msg=f"{name} orientation, row {row}")
            moved = max(moved, np.linalg.norm(r_ees[row, 3:6] - r_ees[0, 3:6]))
        self.assertGreater(moved, 0.02, "the second end effector moves during the run")
        # The first task end effector keeps today's datasets.
        np.testing.assert_array_equal(r_ee, r_ees[:, 0:3])
        np.testing.assert_array_equal(Th_ee, Th_ees[:, 0:3])
        # Targets: the scenario's desired poses (desired.<name>), constant here.
        np.testing.assert_allclose(r_des[0], [1.20, 0.64, -0.75, 1.22, -0.50, -0.80], atol=1e-12)
        np.testing.assert_allclose(zyx(Th_des[-1, 3:6]), zyx(np.radians([140, -60, -140])),
                                   atol=1e-12)

    def test_both_pose_errors_decay_like_the_papers(self):
        # K_v = K_omega = 1 on the ideal test-bed: each driven end effector's position error
        # decays like exp(-t) (eq. 11 with the stacked J_d), as the paper's single arm does.
        with h5py.File(self.log, "r") as f:
            t, r, d = f["t"][()], f["r_ees_ine"][()], f["r_ees_desired_ine"][()]
        for k, name in enumerate(("left_tcp", "right_tcp")):
            e = np.linalg.norm(r[:, 3 * k:3 * k + 3] - d[:, 3 * k:3 * k + 3], axis=1)
            self.assertGreater(e[0], 0.1, name)
            for tt in (0.5, 1.0, 1.5):
                i = int(np.searchsorted(t, tt))
                self.assertAlmostEqual(e[i] / e[0], np.exp(-t[i]), delta=0.01,
                                       msg=f"{name} at t = {t[i]} s")

    def test_validation_reports_both_end_effectors(self):
        with h5py.File(self.validation, "r") as f:
            summary = json.loads(f.attrs["summary_json"])
            for name in ("left_tcp", "right_tcp"):
                g = f"/free_floating/diff/end_effectors/{name}"
                self.assertIn(g + "/r_ee_ine", f)
                sim = f[f"/free_floating/sim/end_effectors/{name}/r_ee_ine"][()]
                hil = f[f"/free_floating/hil/end_effectors/{name}/r_ee_ine"][()]
                np.testing.assert_allclose(f[g + "/r_ee_ine"][()], sim - hil, atol=1e-12)
            # The first end effector's group is the same as today's r_ee_ine.
            np.testing.assert_allclose(f["/free_floating/sim/end_effectors/left_tcp/r_ee_ine"][()],
                                       f["/free_floating/sim/r_ee_ine"][()], atol=0)
            right_sim = f["/free_floating/sim/end_effectors/right_tcp/r_ee_ine"][()]
            self.assertGreater(np.linalg.norm(right_sim - f["/free_floating/sim/r_ee_ine"][()],
                                              axis=1).min(), 0.5,
                               "the right arm's tool is not the left one's")
        ees = summary["free_floating"]["end_effectors"]
        self.assertEqual(sorted(ees), ["left_tcp", "right_tcp"])
        for name, e in ees.items():
            # Ideal test-bed: the MuJoCo simulation follows the log to well within a millimetre.
            self.assertLess(e["ee_position_max_m"], 1e-3, name)
            self.assertLess(e["ee_rotation_angle_max_rad"], 1e-2, name)
            self.assertIn(f"end effector {name}: within", self.validate.stdout + "\n".join(
                summary["verdict"]["notes"]))
        self.assertEqual(ees["left_tcp"]["ee_position_max_m"],
                         summary["free_floating"]["ee_position_max_m"])

    def test_report_draws_each_end_effector(self):
        for stem in ("fig18_ee_left_tcp_pose", "fig19_ee_left_tcp_pose_differences",
                     "fig20_ee_right_tcp_pose", "fig21_ee_right_tcp_pose_differences"):
            self.assertTrue(os.path.isfile(os.path.join(self.report_dir, stem + ".png")), stem)
        with open(os.path.join(self.report_dir, "index.html"), encoding="utf-8") as f:
            page = f.read()
        self.assertIn("Figure 20: End effector right_tcp: pose in Pi_ine", page)
        self.assertIn("end effector right_tcp: position x", page)


if __name__ == "__main__":
    unittest.main()
