#pragma once
// The real-robot link: a KUKA Fast Robot Interface (FRI 1.15) client over UDP, as a
// RobotInterface. It follows the facts sheet (shared/reference/kuka_fri_protocol.md):
//   - binds the client port on all interfaces, never sends before a monitoring message came,
//     answers monitoring messages only (§1, §7);
//   - MONITORING_WAIT / _READY: echoes monitorData.commandedJointPosition; COMMANDING_WAIT:
//     echoes ipoData.jointPosition; COMMANDING_ACTIVE: absolute joint positions, a target
//     integrated from the HIL controller's desired joint velocities, starting from the IPO
//     setpoint at entry, clamped to the position limits (minus a margin), the velocity limits
//     and a maximum step per answer; IDLE: no answer (§7). FriOptions::command_mode TORQUE /
//     WRENCH adds FriOptions::joint_torque / wrench (set_joint_torque(), set_wrench()) to the
//     COMMANDING_WAIT and _ACTIVE answers (§7); a controller announcing another
//     clientCommandMode there is a Fault (the run would command what the robot ignores);
//   - requestedTransformations (§4.1): each requested name is answered in commandedTransformations
//     with the configured frame (FriOptions::transformations, translation in mm at the wire) and
//     the monitoring message's time stamp, as the SDK's TransformationProvider example does; a
//     name that is not configured is a Fault;
//   - command sequenceCounter from 0, +1 per message actually sent; reflected = sequenceCounter
//     of the monitoring message answered; the receive multiplier counts non-IDLE messages (§8);
//   - drains the socket and answers only the newest message (§9);
//   - accepts datagrams only from the configured controller address and port (or, with no
//     host given, from the first controller heard); others are counted and dropped (§1).
// Joint quantities cross the wire in KUKA's convention: axis k carries model joint o[k],
// theta_kuka[k] = s[o[k]] * theta_model[o[k]] with s = Arm::controller_joint_sign (joints 2, 4, 6
// negated for the paper's iiwa 14 table) and o = Arm::controller_joint_order (model_to_controller).
//
// read() also gives monitorData.externalTorque (RobotState::tau_external, model convention) when
// the controller sends it. In TORQUE mode a write() whose command carries tau_feedforward (the
// emulation's torques) sets the torque of that answer and the next ones; stop() zeroes it.
//
// For the HIL loop, the first read() blocks until the session reaches COMMANDING_ACTIVE
// (answering the earlier states itself); every later read() blocks until the next monitoring
// message that is due an answer, and the following write() sends that answer. The run ends
// (ConnectionLost, with a message) on a receive timeout, IDLE, the session leaving
// COMMANDING_ACTIVE, quality below GOOD or a safety state other than NORMAL_OPERATION while
// commanding; from then on the client stops commanding and holds the last target. Fault: the
// controller announces a send period or multiplier other than the scenario's, or omits the IPO
// setpoint in a commanding state (the SDK aborts there, §7), or a socket error.
//
// A read() that finds the previous message still unanswered (the loop's fault injection
// dropped or delayed that command, so write() never came) answers it first with the previous
// velocity continued, as the simulated robots keep executing the previous command; counted in
// FriStats::answers_without_write. Loss on the wire itself is the test-bed's to inject.
//
// After construction read() and write() do not allocate, throw or lock
// (tests/fri/test_fri_robot.cpp counts heap allocations).
#include <netinet/in.h>

#include <array>
#include <cstdint>
#include <string>

#include "spacehil/fri/fri_codec.hpp"
#include "spacehil/model/data.hpp"
#include "spacehil/scenario/fri_options.hpp"
#include "spacehil/robot/robot_interface.hpp"

namespace spacehil {

struct FriStats {
  std::uint64_t monitoring_received = 0;  // valid monitoring messages from the controller
  std::uint64_t commands_sent = 0;        // = the next command sequenceCounter
  std::uint64_t foreign_dropped = 0;      // datagrams from another address or port
  std::uint64_t invalid_dropped = 0;      // from the controller, but not a valid monitoring message
  std::uint64_t stale_skipped = 0;        // taken in but not answered: a newer one was queued behind
  std::uint64_t answers_without_write = 0;  // read() answered because write() did not come
  std::uint64_t send_errors = 0;
  std::uint64_t velocity_clamped = 0;     // commanding answers with a step clamped
  std::uint64_t position_clamped = 0;     // commanding answers held at a position limit
  std::uint64_t transformations_sent = 0;  // commandedTransformations entries sent
  fri::CodecError last_codec_error = fri::CodecError::None;
  fri::FRIConnectionQuality quality = fri::POOR;  // latest announced
  // Monitoring messages per announced quality (POOR..EXCELLENT) while commanding.
  std::array<std::uint64_t, 4> commanding_quality{};
  std::uint32_t states_visited = 0;       // bit (1 << FRISessionState) per state seen
  std::uint32_t last_monitoring_sequence = 0;
  std::uint32_t last_reflected = 0;       // reflectedSequenceCounter of the latest command sent
  // The session's state changes as announced, in order (the first 32).
  static constexpr int kMaxTransitions = 32;
  std::array<std::array<std::uint8_t, 2>, kMaxTransitions> transitions{};
  int transition_count = 0;
};

class FriRobot final : public RobotInterface {
 public:
  // Opens the UDP socket and binds options.client_port (0: any free port, see local_port()).
  // Throws std::runtime_error naming what failed (arm without 7 joints, host not found, port in
  // use).
  FriRobot(const Arm& arm, const FriOptions& options, const FriEndpoint& robot);
  ~FriRobot() override;
  FriRobot(const FriRobot&) = delete;
  FriRobot& operator=(const FriRobot&) = delete;

  int n() const override { return fri::kJoints; }
  std::string name() const override;
  RobotStatus read(RobotState& state) override;
  RobotStatus write(const RobotCommand& command) override;
  // Stop commanding: the target is held from now on (an answer still due goes out with it).
  void stop() override;
  std::string error() const override { return error_buf_; }
  std::uint32_t flags() const override { return flags_; }

  int local_port() const { return local_port_; }
  const FriStats& stats() const { return stats_; }
  fri::FRISessionState session_state() const { return session_; }
  // The latest target sent in COMMANDING_ACTIVE, KUKA convention and axis order [rad].
  const std::array<double, fri::kJoints>& target() const { return target_; }
  // TORQUE mode: the additional joint torques [N m, model convention] of the following
  // commanding answers; WRENCH mode: the wrench [Fx, Fy, Fz, tau_A, tau_B, tau_C] (as on the
  // wire). Allocation-free; torques of another size than 7 are ignored.
  void set_joint_torque(const VectorJ& tau_model);
  void set_wrench(const std::array<double, 6>& wrench);
  // Polled when a signal interrupts the wait for a message (e.g. set by SIGINT): read() then
  // returns Fault "interrupted" instead of waiting for the timeout.
  void set_interrupt(const volatile bool* flag) { interrupt_ = flag; }

 private:
  double now() const;
  bool wait_readable(double deadline);  // false: deadline passed
  // Receives everything queued; true if one of the accepted messages is due an answer.
  bool drain();
  // Takes in one accepted message; true if it is due an answer (§8). Sets status_ on the
  // conditions that end the run.
  bool process(const fri::FRIMonitoringMessage& m);
  // Answers the newest message as its state demands (the HIL command: `velocity`, KUKA order).
  void answer(const double* velocity);
  void answer_commanding(const double* velocity);
  void send_positions(const double* q);
  RobotStatus fail(RobotStatus status, const char* format, ...) __attribute__((format(printf, 3, 4)));
  void fill_state(RobotState& state);

  FriOptions opt_;
  FriEndpoint endpoint_;
  FixedBaseModel model_;
  Data data_;
  std::array<double, fri::kJoints> lo_{}, hi_{}, vmax_{};  // KUKA convention, margin applied
  int fd_ = -1;
  int local_port_ = 0;
  sockaddr_in robot_addr_{};
  bool robot_known_ = false;  // robot_addr_ set (configured, or locked onto the first sender)

  fri::FRIMonitoringMessage in_;
  fri::FRICommandMessage out_;
  std::array<std::uint8_t, 2048> rx_{};
  std::array<std::uint8_t, fri::kMaxDatagramBytes> tx_{};

  // The newest accepted monitoring message, KUKA convention.
  fri::FRISessionState session_ = fri::IDLE;
  bool session_started_ = false;  // a non-IDLE state was seen
  std::uint32_t sequence_ = 0;
  fri::FRIConnectionQuality quality_ = fri::POOR;
  fri::SafetyState safety_ = fri::NORMAL_OPERATION;
  fri::ClientCommandMode command_mode_ = fri::NO_COMMAND_MODE;
  std::uint32_t announced_period_ms_ = 0, announced_multiplier_ = 0;
  bool has_ipo_ = false, has_commanded_ = false, has_measured_ = false, has_external_ = false;
  std::array<double, fri::kJoints> measured_{}, commanded_{}, torque_{}, ipo_{}, external_{};
  double stamp_ = 0.0, stamp0_ = -1.0;
  bool has_stamp_ = false;
  double last_valid_time_ = -1.0;
  std::uint32_t multiplier_count_ = 0;  // non-IDLE messages since the last answer (§8)
  std::uint32_t stamp_sec_ = 0, stamp_nanosec_ = 0;  // of the newest monitoring message
  std::array<int, fri::kMaxTransformations> requested_{};  // indices into opt_.transformations
  int requested_count_ = 0;
  std::array<double, fri::kJoints> torque_wire_{};  // KUKA convention
  std::array<std::array<double, fri::kMaxMatrixElements>, fri::kMaxTransformations> frame_wire_{};

  // The HIL side.
  bool commanding_ = false;  // COMMANDING_ACTIVE reached and the run going
  bool pending_ = false;     // the newest message is due an answer not yet sent
  bool holding_ = false;     // stop() or a fatal condition: the target no longer moves
  bool feedforward_ = false;  // TORQUE mode with the loop's torques (RobotCommand::tau_feedforward)
  std::array<double, fri::kJoints> target_{};
  std::array<double, fri::kJoints> last_velocity_{};
  double started_ = -1.0;  // first read()
  const volatile bool* interrupt_ = nullptr;
  RobotStatus status_ = RobotStatus::Ok;
  std::uint32_t flags_ = 0;
  char error_buf_[384] = {};  // fixed: a failing read() must not allocate either
  FriStats stats_;
};

// "fri", "fri:HOST", "fri:HOST:PORT" -> endpoint; throws std::invalid_argument naming the
// problem (not "fri", empty host, port not in 1..65535).
FriEndpoint parse_fri_robot_spec(const std::string& spec);

}  // namespace spacehil
