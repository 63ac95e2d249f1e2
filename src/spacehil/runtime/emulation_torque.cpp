#include "spacehil/runtime/emulation_torque.hpp"

#include "spacehil/dynamics/rigid_body_dynamics.hpp"

namespace spacehil {
namespace {

FixedBaseModel weightless_ground(const Scenario& sc) {
  FixedBaseModel m = emulation_ground_model(sc);
  m.gravity_ine.setZero();  // the robot's controller compensates gravity itself
  return m;
}

}  // namespace

EmulationTorqueFeedforward::EmulationTorqueFeedforward(const Scenario& sc)
    : ground_(weightless_ground(sc)), data_(ground_) {
  const int n = sc.system.arm.n;
  for (VectorJ* v : {&q_, &v_, &a_, &tau_}) v->setZero(n);
}

const VectorJ& EmulationTorqueFeedforward::update(const Emulation& e, double period) {
  const int n = ground_.arm.n;
  const EmulationCycle& c = e.cycle();  // the state at the step's start
  const auto dtheta_end = e.q_v().tail(n);
  q_ = 0.5 * (c.theta_emulated + e.theta());
  v_ = 0.5 * (c.dtheta_emulated + dtheta_end);
  a_ = (dtheta_end - c.dtheta_emulated) / period;
  rnea(ground_, data_, q_, v_, a_);
  tau_ = data_.tau.head(n) - c.tau_ext;
  return tau_;
}

}  // namespace spacehil
