#include "spacehil/fri/fri_external_torque.hpp"

namespace spacehil::fri {

ExternalTorqueEstimator::ExternalTorqueEstimator(const FixedBaseModel& model)
    : mj_(model), n_(model.arm.n) {
  for (VectorJ* v : {&theta_prev_, &dtheta_prev_, &q_mid_, &v_mid_, &tau_model_, &tau_ext_}) v->setZero(n_);
}

const VectorJ& ExternalTorqueEstimator::update(double t, const VectorJ& theta, const VectorJ& dtheta,
                                               const VectorJ& tau_measured) {
  const double dt = t - t_prev_;
  if (have_prev_ && dt > 0.0) {
    q_mid_ = 0.5 * (theta + theta_prev_);
    v_mid_ = 0.5 * (dtheta + dtheta_prev_);
    mj_.set_state(q_mid_, v_mid_);
    mjData* d = mj_.data();
    for (int i = 0; i < n_; ++i) d->qacc[i] = (dtheta[i] - dtheta_prev_[i]) / dt;
    mj_.inverse();
    for (int i = 0; i < n_; ++i) tau_model_[i] = d->qfrc_inverse[i];
    tau_ext_ = tau_model_ - tau_measured;
  } else if (!have_prev_) {
    tau_ext_.setZero(n_);
  }
  have_prev_ = true;
  t_prev_ = t;
  theta_prev_ = theta;
  dtheta_prev_ = dtheta;
  return tau_ext_;
}

}  // namespace spacehil::fri
