#pragma once
// Microgravity emulation in a robot's torque command mode (issue 15, docs/emulation.md; FRI's
// TORQUE client command mode, fri.command_mode: torque): the robot's joint impedance holds it at
// the emulated joints (the position setpoint of every command), and on top of it the robot is
// given the torque that moves the ground arm along the emulated motion, so that the impedance
// has next to nothing to do and may be soft:
//   tau_add = M_g(theta) ddtheta_e + C_g(theta, dtheta) dtheta - tau_ext
// (the ground arm's inverse dynamics without gravity, which the robot's controller compensates
// itself, at the midpoint of the step just integrated with its mean acceleration), minus this
// cycle's external torque: the environment pushes the real arm too, and the emulated arm has
// already received that push, so the robot must not be moved by it a second time (without this
// term the impedance deflects by (M_g M_ff^-1 - I) tau_ext; the contact then meets the real arm
// somewhere else).
// The external torque must be the robot's own, of the latest sample (emulation.external_torque:
// fri): spacehil's dynamics compensation is one period behind (central differences), and fed
// back through M_g M_ff^-1 and the soft impedance's fast coupled wrist modes it ran away
// (joints 5 and 7 in antiphase, doubling every 3 ms; joint 7 beyond 135 deg/s within 44 ms), so
// the scenario parser refuses that combination. Allocation-free after construction.
#include "spacehil/model/data.hpp"
#include "spacehil/runtime/emulation.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil {

class EmulationTorqueFeedforward {
 public:
  explicit EmulationTorqueFeedforward(const Scenario& sc);
  // After Emulation::step() over `period` s: the torque for the command this cycle sends.
  const VectorJ& update(const Emulation& emulation, double period);
  const VectorJ& torque() const { return tau_; }

 private:
  FixedBaseModel ground_;  // the test-bed's arm and mounting, zero gravity
  Data data_;
  VectorJ q_, v_, a_, tau_;
};

}  // namespace spacehil
