#include "spacehil/mujoco/mujoco_model.hpp"

#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <utility>

namespace spacehil::mujoco {
namespace {

std::mutex& load_mutex() {
  static std::mutex m;
  return m;
}

mjModel* load_from_string(const std::string& xml, std::string& warning) {
  // mjVFS is a few MB in 2.2.2 (fixed arrays): keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* fname = "spacehil_model.xml";
  const int size = static_cast<int>(xml.size());
  if (mj_makeEmptyFileVFS(vfs.get(), fname, size) != 0) {
    throw std::runtime_error("MuJoCo: cannot create a virtual file for the MJCF text");
  }
  const int idx = mj_findFileVFS(vfs.get(), fname);
  if (idx < 0) throw std::runtime_error("MuJoCo: virtual file not found after creation");
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());

  char error[1024] = "";
  mjModel* m = nullptr;
  {
    const std::lock_guard<std::mutex> lock(load_mutex());
    m = mj_loadXML(fname, vfs.get(), error, sizeof error);
  }
  mj_deleteVFS(vfs.get());
  if (m == nullptr) {
    throw std::runtime_error(std::string("MuJoCo: ") +
                             (error[0] != '\0' ? error : "mj_loadXML failed without a message"));
  }
  warning = error;
  return m;
}

}  // namespace

MatrixVV velocity_basis(const Matrix3d& R_ine_sat, int n) {
  MatrixVV T = MatrixVV::Identity(6 + n, 6 + n);
  T.block<3, 3>(3, 3) = R_ine_sat;
  return T;
}

MujocoModel::MujocoModel(const std::string& mjcf_xml) {
  take_ownership(load_from_string(mjcf_xml, warning_));
}

MujocoModel::MujocoModel(const SystemModel& model, const MjcfOptions& options)
    : MujocoModel(mjcf_from_model(model, options)) {
  if (!floating_) throw std::runtime_error("MuJoCo model of a SystemModel has no free joint");
}

MujocoModel::MujocoModel(const FixedBaseModel& model, const MjcfOptions& options)
    : MujocoModel(mjcf_from_model(model, options)) {
  if (floating_) throw std::runtime_error("MuJoCo model of a FixedBaseModel has a free joint");
}

MujocoModel::~MujocoModel() {
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
}

MujocoModel::MujocoModel(MujocoModel&& o) noexcept
    : m_(std::exchange(o.m_, nullptr)),
      d_(std::exchange(o.d_, nullptr)),
      floating_(o.floating_),
      n_(o.n_),
      nv_(o.nv_),
      partners_(o.partners_),
      ee_site_(o.ee_site_),
      warning_(std::move(o.warning_)) {}

MujocoModel& MujocoModel::operator=(MujocoModel&& o) noexcept {
  if (this != &o) {
    if (d_ != nullptr) mj_deleteData(d_);
    if (m_ != nullptr) mj_deleteModel(m_);
    m_ = std::exchange(o.m_, nullptr);
    d_ = std::exchange(o.d_, nullptr);
    floating_ = o.floating_;
    n_ = o.n_;
    nv_ = o.nv_;
    partners_ = o.partners_;
    ee_site_ = o.ee_site_;
    warning_ = std::move(o.warning_);
  }
  return *this;
}

void MujocoModel::take_ownership(mjModel* m) {
  m_ = m;
  try {
    check_layout();
  } catch (...) {
    mj_deleteModel(m_);
    m_ = nullptr;
    throw;
  }
  d_ = mj_makeData(m_);
  if (d_ == nullptr) {
    mj_deleteModel(m_);
    m_ = nullptr;
    throw std::runtime_error("MuJoCo: mj_makeData failed");
  }
  ee_site_ = mj_name2id(m_, mjOBJ_SITE, "ee");
}

void MujocoModel::check_layout() {
  const mjModel* m = m_;
  if (m->njnt == 0) throw std::runtime_error("MuJoCo model has no joints");
  floating_ = m->jnt_type[0] == mjJNT_FREE;
  const int first = floating_ ? 1 : 0;
  int last = m->njnt;  // the arm's joints end where the trailing free joints begin
  while (last > first && m->jnt_type[last - 1] == mjJNT_FREE) --last;
  partners_ = m->njnt - last;
  for (int j = last; j < m->njnt; ++j)
    if (m->body_parentid[m->jnt_bodyid[j]] != 0)
      throw std::runtime_error("MuJoCo model: a free joint after the arm must be on a child of the world");
  n_ = last - first;
  nv_ = (floating_ ? 6 : 0) + n_;
  if (n_ > kMaxJoints) {
    throw std::runtime_error("MuJoCo model has " + std::to_string(n_) + " arm joints (at most " +
                             std::to_string(kMaxJoints) + ")");
  }
  if (m->nv != nv_ + 6 * partners_ || m->nq != nv_ + (floating_ ? 1 : 0) + 7 * partners_) {
    throw std::runtime_error("MuJoCo model: nq/nv do not match one free joint + hinges");
  }
  if (floating_) {
    const int body = m->jnt_bodyid[0];
    if (m->body_parentid[body] != 0 || m->jnt_qposadr[0] != 0 || m->jnt_dofadr[0] != 0) {
      throw std::runtime_error("MuJoCo model: the free joint must be the first joint, on a "
                               "child of the world");
    }
    const double* ip = m->body_ipos + 3 * body;
    if (std::fabs(ip[0]) + std::fabs(ip[1]) + std::fabs(ip[2]) > 1e-12) {
      throw std::runtime_error("MuJoCo model: the free body's frame must be at its CoM "
                               "(body_ipos = 0), as our satellite frame is");
    }
    const double* jp = m->jnt_pos;  // free joints sit at the body origin; keep it explicit
    if (std::fabs(jp[0]) + std::fabs(jp[1]) + std::fabs(jp[2]) > 0.0) {
      throw std::runtime_error("MuJoCo model: the free joint must sit at the body origin");
    }
  }
  for (int j = 0; j < n_; ++j) {
    const int jj = first + j;
    if (m->jnt_type[jj] != mjJNT_HINGE && m->jnt_type[jj] != mjJNT_SLIDE) {
      throw std::runtime_error("MuJoCo model: joint " + std::to_string(jj) +
                               " is neither a hinge nor a slide");
    }
    const int qpos_adr = (floating_ ? 7 : 0) + j, dof_adr = (floating_ ? 6 : 0) + j;
    if (m->jnt_qposadr[jj] != qpos_adr || m->jnt_dofadr[jj] != dof_adr) {
      throw std::runtime_error("MuJoCo model: joints are not in depth-first order");
    }
  }
}

int MujocoModel::id(mjtObj type, const std::string& name) const {
  const int i = mj_name2id(m_, type, name.c_str());
  if (i < 0) throw std::runtime_error("MuJoCo model has no object named '" + name + "'");
  return i;
}

void MujocoModel::clear_inputs() {
  mju_zero(d_->qfrc_applied, m_->nv);
  mju_zero(d_->xfrc_applied, 6 * m_->nbody);
  mju_zero(d_->qacc, m_->nv);
  if (m_->nu > 0) mju_zero(d_->ctrl, m_->nu);
}

Matrix3d MujocoModel::attitude() const {
  if (!floating_) return Matrix3d::Identity();
  const double* q = d_->qpos + 3;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

void MujocoModel::apply_T(const double* in, double* out, bool transpose) const {
  int k0 = 0;
  if (floating_) {
    const Matrix3d R = attitude();
    const Eigen::Map<const Vector3d> w(in + 3);
    const Vector3d w_out = transpose ? Vector3d(R.transpose() * w) : Vector3d(R * w);
    for (int k = 0; k < 3; ++k) out[k] = in[k];
    for (int k = 0; k < 3; ++k) out[3 + k] = w_out[k];
    k0 = 6;
  }
  for (int k = k0; k < nv_; ++k) out[k] = in[k];
}

VectorV MujocoModel::to_ours(const double* mj) const {
  VectorV v(nv_);
  apply_T(mj, v.data(), false);
  return v;
}

void MujocoModel::from_ours(const VectorV& ours, double* mj) const {
  if (ours.size() != nv_) {
    throw std::invalid_argument("MujocoModel: vector of size " + std::to_string(ours.size()) +
                                ", expected nv = " + std::to_string(nv_));
  }
  apply_T(ours.data(), mj, true);
}

void MujocoModel::set_state(const SatellitePose& pose, const VectorJ& theta_m,
                            const VectorV& q_v) {
  if (!floating_) throw std::logic_error("MujocoModel::set_state(pose, ...) on a fixed base");
  if (theta_m.size() != n_) throw std::invalid_argument("MujocoModel::set_state: theta size");
  Eigen::Quaterniond q(pose.R_ine_sat);
  q.normalize();
  double* qpos = d_->qpos;
  for (int k = 0; k < 3; ++k) qpos[k] = pose.r_s_ine[k];
  qpos[3] = q.w();
  qpos[4] = q.x();
  qpos[5] = q.y();
  qpos[6] = q.z();
  for (int j = 0; j < n_; ++j) qpos[7 + j] = theta_m[j];
  from_ours(q_v, d_->qvel);  // uses the attitude just written
}

void MujocoModel::set_state(const VectorJ& theta_m, const VectorJ& dtheta_m) {
  if (floating_) {
    throw std::logic_error("MujocoModel::set_state(theta, dtheta) on a floating model");
  }
  if (theta_m.size() != n_ || dtheta_m.size() != n_) {
    throw std::invalid_argument("MujocoModel::set_state: joint vector size");
  }
  for (int j = 0; j < n_; ++j) {
    d_->qpos[j] = theta_m[j];
    d_->qvel[j] = dtheta_m[j];
  }
}

void MujocoModel::set_generalized_force(const VectorV& Q) { from_ours(Q, d_->qfrc_applied); }
void MujocoModel::set_acceleration(const VectorV& dq_v) { from_ours(dq_v, d_->qacc); }

SatellitePose MujocoModel::satellite_pose() const {
  if (!floating_) throw std::logic_error("MujocoModel::satellite_pose on a fixed base");
  SatellitePose p;
  p.r_s_ine = Eigen::Map<const Vector3d>(d_->qpos);
  p.R_ine_sat = attitude();
  return p;
}

VectorJ MujocoModel::joint_positions() const {
  VectorJ th(n_);
  const int a = floating_ ? 7 : 0;
  for (int j = 0; j < n_; ++j) th[j] = d_->qpos[a + j];
  return th;
}

VectorV MujocoModel::velocity() const { return to_ours(d_->qvel); }
VectorV MujocoModel::acceleration() const { return to_ours(d_->qacc); }
VectorV MujocoModel::bias_force() const { return to_ours(d_->qfrc_bias); }
VectorV MujocoModel::inverse_force() const { return to_ours(d_->qfrc_inverse); }
VectorV MujocoModel::applied_force() const { return to_ours(d_->qfrc_applied); }

void MujocoModel::mass_matrix(MatrixVV& M) const {
  if (partners_ > 0) throw std::logic_error("MujocoModel::mass_matrix: the model has free bodies besides the system");
  M.resize(nv_, nv_);
  // mj_fullM writes row-major; M_mj is symmetric, so the column-major buffer holds it too.
  mj_fullM(m_, M.data(), d_->qM);
  if (floating_) {
    const Matrix3d R = attitude();
    // T M T^T with T = blockdiag(I, R, I): rows 3..5 by R, columns 3..5 by R^T.
    M.middleRows(3, 3) = (R * M.middleRows(3, 3)).eval();
    M.middleCols(3, 3) = (M.middleCols(3, 3) * R.transpose()).eval();
  }
}

void MujocoModel::site_jacobian(int site, Matrix6V& J) const {
  if (site < 0 || site >= m_->nsite) throw std::out_of_range("MujocoModel: bad site id");
  if (partners_ > 0) throw std::logic_error("MujocoModel::site_jacobian: the model has free bodies besides the system");
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor, 3, kMaxDof> jp(3, nv_), jr(3, nv_);
  mj_jacSite(m_, d_, jp.data(), jr.data(), site);
  J.resize(6, nv_);
  J.topRows<3>() = jp;
  J.bottomRows<3>() = jr;
  if (floating_) {
    // J_ours = J_mj T^T: columns 3..5 times R^T.
    J.middleCols<3>(3) = (J.middleCols<3>(3) * attitude().transpose()).eval();
  }
}

void MujocoModel::site_pose(int site, Matrix3d& R_ine_site, Vector3d& r_site_ine) const {
  if (site < 0 || site >= m_->nsite) throw std::out_of_range("MujocoModel: bad site id");
  r_site_ine = Eigen::Map<const Vector3d>(d_->site_xpos + 3 * site);
  // site_xmat is row-major.
  R_ine_site = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
      d_->site_xmat + 9 * site);
}

}  // namespace spacehil::mujoco
