#pragma once
// A HIL run on a simulated robot that keeps every log record in memory (tests of the loop).
#include <string>
#include <vector>

#include "spacehil/runtime/hil_loop.hpp"

namespace spacehil {
class MujocoTestbed;
}

namespace spacehil::test {

// One period of the test-bed's flange driven at v_base (base axes) by the position rows'
// pseudo-inverse of the ground arm's Jacobian at theta (d: the test-bed model's workspace): the
// command written, the robot advanced by T.
void drive_flange(MujocoTestbed& robot, Data& d, const VectorJ& theta, const Vector3d& v_base, double T);

struct LoggedRun {
  RunSummary summary;
  std::vector<LogRecord> log;
};

// run_hil_loop(sc, robot, simulated-time pacer) with the records reserved up front (so the
// loop's own allocations can be counted around it: `allocations` receives them when given).
LoggedRun run_logged(const Scenario& sc, SimulatedRobot& robot, long* allocations = nullptr);

// The paper's arm and satellite emulated on test-bed `testbed_yaml` (a flow mapping's inside,
// e.g. "kind: ideal"), 1 kHz, with `emulation_yaml` (indented keys) as the emulation section and
// a target the Jacobian-transpose law reaches slowly: 6 cm and 6 deg from the start pose.
Scenario emulation_test_scenario(const std::string& testbed_yaml, const std::string& emulation_yaml,
                                 double duration);

}  // namespace spacehil::test
