#pragma once
// FRI 1.15 messages for tests, benchmarks and the fuzz corpus, built through the protobuf API.
#include "spacehil/fri/fri_codec.hpp"

namespace spacehil::test {

// The facts sheet's worked example (§12): monitoring {seq 1, commandedJointPosition
// [0, 0.5, 0, -1, 0, 0.5, 0], MONITORING_WAIT, GOOD, sendPeriod 1, multiplier 1} and the
// client's answer {seq 0, reflected 1, the same 7 positions}.
fri::FRIMonitoringMessage fri_example_monitoring();
fri::FRICommandMessage fri_example_command();

// A full LBR monitoring message as a controller sends it in COMMANDING_ACTIVE (robot info, all
// five joint vectors, timestamp, connection info, IPO data); `everything` adds the rest of the
// schema (IO values, a requested transformation, endOfMessageData) so that every field is set.
fri::FRIMonitoringMessage fri_full_monitoring(bool everything);
// A command with joint positions, torques and a wrench; `everything` adds a transformation, an
// IO value and endOfMessageData.
fri::FRICommandMessage fri_full_command(bool everything);

void fri_fill_io(fri::FriIOValue& io, const std::string& name, fri::FriIOType type);
void fri_fill_transformation(fri::Transformation& t, const std::string& name);

}  // namespace spacehil::test
