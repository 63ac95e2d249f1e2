#pragma once
// RAII owner of a MuJoCo model and data (MuJoCo 2.2.2) built from MJCF text, and the
// conversions between our state / forces and MuJoCo's qpos, qvel, qacc and qfrc_*.
//
// Supported layouts (what mjcf_from_model generates, checked on construction):
//   floating: joint 0 is a free joint on a child of the world whose body frame origin is its
//     CoM (body_ipos = 0), followed by n hinge joints of the arm, in chain order;
//   fixed base: n hinge joints only;
//   either followed by free joints of other bodies under the world (a reactive mock-up in the
//     pure reference of an emulation, MjcfOptions::mockup_free_body): their qpos/qvel come after
//     the arm's, outside q_v (nv() leaves them out; mass_matrix and site_jacobian refuse them).
//
// Generalised coordinates, floating system (n arm joints, nv = 6 + n):
//   qpos_mj = [r_s_ine; q(R_ine_sat) as (w, x, y, z); theta_m]            (7 + n)
//   qvel_mj = [v_s (inertial axes); omega_s in SATELLITE axes; dtheta_m]  (MuJoCo free joint)
//   q_v     = [v_s; omega_s in INERTIAL axes; dtheta_m]                   (ours, eq. 2)
// so q_v = T qvel_mj with the orthogonal T = blockdiag(I3, R_ine_sat, I_n), T^-1 = T^T.
// Consequences (T depends on the attitude only):
//   - accelerations: qacc_mj = d/dt(T^T q_v) = T^T dq_v + (dT^T/dt) q_v, and the last term is
//     -R^T [omega]x omega = 0, so dq_v = T qacc_mj exactly;
//   - forces (power Q . q_v = qfrc . qvel): Q = T qfrc_mj (applied, bias, inverse, ...);
//   - mass matrix (kinetic energy): M_ours = T M_mj T^T;
//   - Jacobians (twist = J q_v = J_mj qvel): J_ours = J_mj T^T; our twist order is
//     [v; omega] (linear first), MuJoCo's mj_jac* give jacp and jacr separately.
// Fixed base: qpos = theta_m, qvel = dtheta_m, T = I.
//
// Loading is serialised by a global mutex (mj_loadXML keeps global parser state in 2.2.2).
// The conversion methods do not allocate; the MuJoCo calls (forward, inverse) are MuJoCo's own.
#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "spacehil/mujoco/mjcf.hpp"
#include "spacehil/model/data.hpp"

namespace spacehil::mujoco {

// 6 x nv Jacobian, rows [v; omega].
using Matrix6V = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxDof>;

// T = blockdiag(I3, R_ine_sat, I_n): q_v = T qvel_mj (see above).
MatrixVV velocity_basis(const Matrix3d& R_ine_sat, int n);

class MujocoModel {
 public:
  // Compiles MJCF text (through MuJoCo's virtual file system, no file is written). Throws
  // std::runtime_error("MuJoCo: <MuJoCo's message>") if MuJoCo rejects it, and
  // std::runtime_error if the layout is not one of the two above.
  explicit MujocoModel(const std::string& mjcf_xml);
  // mjcf_from_model(model, options), then the above.
  explicit MujocoModel(const SystemModel& model, const MjcfOptions& options = {});
  explicit MujocoModel(const FixedBaseModel& model, const MjcfOptions& options = {});
  ~MujocoModel();
  MujocoModel(MujocoModel&& other) noexcept;
  MujocoModel& operator=(MujocoModel&& other) noexcept;
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;

  mjModel* model() { return m_; }
  const mjModel* model() const { return m_; }
  mjData* data() { return d_; }
  const mjData* data() const { return d_; }
  bool floating() const { return floating_; }
  int n() const { return n_; }    // arm joints
  int nv() const { return nv_; }  // 6 + n or n
  int partner_bodies() const { return partners_; }  // free bodies after the arm
  // Warning MuJoCo left in its error buffer on a successful load (usually empty).
  const std::string& load_warning() const { return warning_; }
  // Id of a named object; throws std::runtime_error if there is none.
  int id(mjtObj type, const std::string& name) const;
  // Id of the site "ee" (mjcf_from_model's end-effector site), or -1.
  int ee_site() const { return ee_site_; }

  // ---- MuJoCo calls on the current mjData ----
  void forward() { mj_forward(m_, d_); }
  void inverse() { mj_inverse(m_, d_); }
  void step() { mj_step(m_, d_); }
  // Clears qfrc_applied, xfrc_applied, ctrl and qacc.
  void clear_inputs();

  // ---- State: ours -> MuJoCo ----
  // Floating system: qpos, qvel from pose, theta_m and q_v = [v_s; omega_s (inertial); dtheta].
  void set_state(const SatellitePose& pose, const VectorJ& theta_m, const VectorV& q_v);
  // Fixed base: qpos = theta_m, qvel = dtheta_m.
  void set_state(const VectorJ& theta_m, const VectorJ& dtheta_m);
  // qfrc_applied = T^T Q (Q = [F_s; tau_s (inertial, about the CoM); tau_m] or tau_m).
  void set_generalized_force(const VectorV& Q);
  // qacc = T^T dq_v (input of mj_inverse).
  void set_acceleration(const VectorV& dq_v);

  // ---- MuJoCo -> ours (T from the current qpos) ----
  SatellitePose satellite_pose() const;  // floating only; quaternion normalised
  VectorJ joint_positions() const;
  VectorV velocity() const;                 // q_v = T qvel
  VectorV acceleration() const;             // dq_v = T qacc
  VectorV bias_force() const;               // T qfrc_bias = C q_v + G (needs forward)
  VectorV inverse_force() const;            // T qfrc_inverse (needs inverse)
  VectorV applied_force() const;            // T qfrc_applied
  // M_ours = T M_mj T^T from qM (needs forward, or mj_kinematics + mj_comPos + mj_crb).
  void mass_matrix(MatrixVV& M) const;
  // [jacp; jacr] T^T of a site (needs forward or mj_kinematics + mj_comPos).
  void site_jacobian(int site, Matrix6V& J) const;
  // World pose of a site (needs forward or mj_kinematics).
  void site_pose(int site, Matrix3d& R_ine_site, Vector3d& r_site_ine) const;
  // R_ine_sat from qpos (identity for the fixed base).
  Matrix3d attitude() const;

 private:
  void take_ownership(mjModel* m);
  void check_layout();
  // out = T^(T) in (transpose = true) or T in, over nv entries.
  void apply_T(const double* in, double* out, bool transpose) const;
  VectorV to_ours(const double* mj) const;
  void from_ours(const VectorV& ours, double* mj) const;

  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  bool floating_ = false;
  int n_ = 0;
  int nv_ = 0;
  int partners_ = 0;
  int ee_site_ = -1;
  std::string warning_;
};

}  // namespace spacehil::mujoco
