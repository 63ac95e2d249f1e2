#include "spacehil/fri/fri_robot.hpp"

#include "spacehil/util/clock.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "spacehil/kinematics/kinematics.hpp"
#include "spacehil/runtime/log_record.hpp"

namespace spacehil {
namespace {

using namespace fri;

// The schema's own names (protobuf keeps them in the descriptor pool: no allocation once the
// pool is built, which the constructor makes sure of).
const char* state_name(int s) { return FRISessionState_Name(s).c_str(); }
const char* quality_name(int q) { return FRIConnectionQuality_Name(q).c_str(); }
const char* safety_name(int s) { return SafetyState_Name(s).c_str(); }

FixedBaseModel fixed_base_of(const Arm& arm) {
  FixedBaseModel m;
  m.arm = arm;
  return m;
}

std::string address_text(const sockaddr_in& a) {
  char ip[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &a.sin_addr, ip, sizeof ip);
  return std::string(ip) + ":" + std::to_string(ntohs(a.sin_port));
}

// Fills every repeated and string field the SDK's buffers allow, at its largest, then clears:
// protobuf keeps the storage, so later decodes and encodes never allocate (see fri_codec.hpp).
void reserve_storage(FRIMonitoringMessage& in, FRICommandMessage& out) {
  const double zeros[kJoints] = {};
  const std::string name(kMaxNameChars, 'x');
  const auto io = [&](FriIOValue* v) {
    v->set_name(name);
    v->set_type(ANALOG);
    v->set_direction(INPUT);
  };
  const auto transformation = [&](Transformation* t) {
    t->set_name(name);
    for (int i = 0; i < kMaxMatrixElements; ++i) t->add_matrix(0.0);
    t->mutable_timestamp()->set_sec(0);
    t->mutable_timestamp()->set_nanosec(0);
  };
  in.mutable_header();
  in.mutable_robotinfo()->mutable_drivestate()->Reserve(kJoints);
  for (int i = 0; i < kJoints; ++i) in.mutable_robotinfo()->add_drivestate(ACTIVE);
  auto* d = in.mutable_monitordata();
  for (JointValues* v : {d->mutable_measuredjointposition(), d->mutable_measuredtorque(),
                         d->mutable_commandedjointposition(), d->mutable_commandedtorque(),
                         d->mutable_externaltorque()}) {
    v->mutable_value()->Reserve(kJoints + 1);
    set_joint_values(*v, zeros);
  }
  for (int i = 0; i < kMaxIOValues; ++i) io(d->add_readiorequest());
  d->mutable_timestamp();
  in.mutable_connectioninfo();
  in.mutable_ipodata()->mutable_jointposition()->mutable_value()->Reserve(kJoints + 1);
  for (int i = 0; i < kMaxTransformations; ++i) transformation(in.add_requestedtransformations());
  in.mutable_endofmessagedata()->mutable_messagechecksum();
  in.Clear();

  auto* c = out.mutable_commanddata();
  for (int i = 0; i < kMaxTransformations; ++i) transformation(c->add_commandedtransformations());
  set_joint_values(*c->mutable_jointposition(), zeros);
  set_joint_values(*c->mutable_jointtorque(), zeros);
  c->mutable_cartesianwrenchfeedforward()->mutable_element()->Resize(kMaxCartesianElements, 0.0);
  out.Clear();
}

}  // namespace

FriEndpoint parse_fri_robot_spec(const std::string& spec) {
  if (spec != "fri" && spec.rfind("fri:", 0) != 0)
    throw std::invalid_argument("'" + spec + "' is not fri, fri:HOST or fri:HOST:PORT");
  FriEndpoint e;
  if (spec == "fri") return e;
  const std::string rest = spec.substr(4);
  const auto colon = rest.find(':');
  e.host = rest.substr(0, colon);
  if (e.host.empty()) throw std::invalid_argument("'" + spec + "': the host is empty (fri:HOST[:PORT])");
  if (colon != std::string::npos) {
    const std::string port = rest.substr(colon + 1);
    char* end = nullptr;
    errno = 0;
    const long p = port.empty() ? 0 : std::strtol(port.c_str(), &end, 10);
    if (port.empty() || errno != 0 || *end != '\0' || p < 1 || p > 65535)
      throw std::invalid_argument("'" + spec + "': the port must be a number in 1..65535, got '" + port + "'");
    e.port = static_cast<int>(p);
  }
  return e;
}

FriRobot::FriRobot(const Arm& arm, const FriOptions& options, const FriEndpoint& robot)
    : opt_(options), endpoint_(robot), model_(fixed_base_of(arm)), data_(model_) {
  const auto bad = [](const std::string& what) { throw std::runtime_error("FRI client: " + what); };
  if (arm.n != kJoints)
    bad("the KUKA LBR has 7 joints, robot model '" + arm.name + "' has " + std::to_string(arm.n));
  if (opt_.send_period_ms < 1) bad("send period must be at least 1 ms");
  if (opt_.receive_multiplier < 1) bad("receive multiplier must be at least 1");
  if (!(opt_.receive_timeout > 0.0) || !(opt_.connect_timeout > 0.0)) bad("timeouts must be positive");
  if (!(opt_.max_step > 0.0)) bad("the maximum step must be positive");
  if (!(opt_.joint_limit_margin >= 0.0)) bad("the joint limit margin must not be negative");
  if (opt_.client_port < 0 || opt_.client_port > 65535 || endpoint_.port < 0 || endpoint_.port > 65535)
    bad("UDP ports must lie in 0..65535");
  validate(arm);  // the controller map is a signed permutation
  for (int i = 0; i < kJoints; ++i) {
    // Controller axis i reads model joint j: its limits, through j's sign.
    const auto k = static_cast<std::size_t>(i);
    const int j = arm.controller_joint_order[k];
    const double s = arm.controller_joint_sign[static_cast<std::size_t>(j)];
    const JointLimits& lim = arm.links[j].limits;
    // The model's interval mapped through the sign: [lo, hi] or [-hi, -lo].
    lo_[k] = (s > 0 ? lim.position_min : -lim.position_max) + opt_.joint_limit_margin;
    hi_[k] = (s > 0 ? lim.position_max : -lim.position_min) - opt_.joint_limit_margin;
    vmax_[k] = lim.velocity_max;
    if (!(lo_[k] < hi_[k]))
      bad("the joint limit margin leaves no range for joint " + std::to_string(j + 1) + " (axis A" +
          std::to_string(i + 1) + ")");
  }
  if (opt_.transformations.size() > static_cast<std::size_t>(kMaxTransformations))
    bad("at most 5 transformations (the SDK's buffers), not " + std::to_string(opt_.transformations.size()));
  for (std::size_t f = 0; f < opt_.transformations.size(); ++f) {
    const FriFrame& fr = opt_.transformations[f];
    if (fr.name.empty() || fr.name.size() > kMaxNameChars) bad("transformation name '" + fr.name + "' must have 1..63 characters");
    if (!fr.rotation.allFinite() || !fr.translation.allFinite()) bad("transformation '" + fr.name + "' is not finite");
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) frame_wire_[f][static_cast<std::size_t>(4 * r + col)] = fr.rotation(r, col);
      frame_wire_[f][static_cast<std::size_t>(4 * r + 3)] = 1e3 * fr.translation[r];  // m -> mm (KUKA's unit)
    }
  }
  model_to_controller(arm, opt_.joint_torque, torque_wire_);  // torques move with their joints
  for (double t : torque_wire_)
    if (!std::isfinite(t)) bad("fri.joint_torque is not finite");
  for (double w : opt_.wrench)
    if (!std::isfinite(w)) bad("fri.wrench is not finite");
  reserve_storage(in_, out_);
  (void)state_name(IDLE);  // builds the descriptor pool now, not in a failing read()

  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) bad(std::string("cannot open a UDP socket: ") + std::strerror(errno));
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_ANY);  // all interfaces, as the SDK (§1)
  local.sin_port = htons(static_cast<std::uint16_t>(opt_.client_port));
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    const int e = errno;
    close(fd_);
    fd_ = -1;
    bad("cannot bind UDP port " + std::to_string(opt_.client_port) + ": " + std::strerror(e));
  }
  socklen_t len = sizeof local;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &len);
  local_port_ = ntohs(local.sin_port);

  if (!endpoint_.host.empty()) {
    addrinfo hints{};
    hints.ai_family = AF_INET;  // FRI is IPv4 (§1)
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    const int rc = getaddrinfo(endpoint_.host.c_str(), nullptr, &hints, &found);
    if (rc != 0 || found == nullptr) {
      close(fd_);
      fd_ = -1;
      bad("cannot resolve the robot controller '" + endpoint_.host + "': " + gai_strerror(rc));
    }
    std::memcpy(&robot_addr_, found->ai_addr, sizeof robot_addr_);
    freeaddrinfo(found);
    // No port given: the controller sends from the client's port number (§1).
    robot_addr_.sin_port = htons(static_cast<std::uint16_t>(endpoint_.port != 0 ? endpoint_.port : local_port_));
    robot_known_ = true;
  }
}

FriRobot::~FriRobot() {
  if (fd_ >= 0) close(fd_);
}

std::string FriRobot::name() const {
  const std::string where = robot_known_ ? address_text(robot_addr_) : "the first controller heard";
  return "fri (KUKA FRI 1.15 client on UDP port " + std::to_string(local_port_) + ", robot " + where + ")";
}

double FriRobot::now() const { return monotonic_seconds(); }

RobotStatus FriRobot::fail(RobotStatus status, const char* format, ...) {
  if (status_ != RobotStatus::Ok) return status_;  // the first cause is the one to report
  va_list args;
  va_start(args, format);
  std::vsnprintf(error_buf_, sizeof error_buf_, format, args);
  va_end(args);
  status_ = status;
  holding_ = true;
  return status_;
}

bool FriRobot::wait_readable(double deadline) {
  for (;;) {
    const double remaining = deadline - now();
    if (remaining <= 0.0) return false;
    timespec ts;
    ts.tv_sec = static_cast<time_t>(remaining);
    ts.tv_nsec = static_cast<long>((remaining - static_cast<double>(ts.tv_sec)) * 1e9);
    pollfd p{fd_, POLLIN, 0};
    const int rc = ppoll(&p, 1, &ts, nullptr);
    if (rc > 0) return true;
    if (rc < 0 && errno == EINTR) {
      if (interrupt_ != nullptr && *interrupt_) {
        fail(RobotStatus::Fault, "interrupted while waiting for the robot controller");
        return true;
      }
      continue;
    }
    if (rc < 0) {
      fail(RobotStatus::Fault, "waiting for the robot controller failed: %s", std::strerror(errno));
      return true;
    }
  }
}

bool FriRobot::drain() {
  // Every queued message is taken in (state, counters, multiplier), but only the newest is
  // answered (§9): if any of them was due an answer, the newest gets it.
  bool due = false;
  std::uint64_t accepted = 0;
  while (status_ == RobotStatus::Ok) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    // MSG_TRUNC: the real length, so that a datagram over 1500 bytes is seen as such (§1).
    const ssize_t n = recvfrom(fd_, rx_.data(), rx_.size(), MSG_DONTWAIT | MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      fail(RobotStatus::Fault, "receiving from the robot controller failed: %s", std::strerror(errno));
      break;
    }
    if (robot_known_ && (from.sin_family != AF_INET || from.sin_addr.s_addr != robot_addr_.sin_addr.s_addr ||
                         from.sin_port != robot_addr_.sin_port)) {
      ++stats_.foreign_dropped;
      continue;
    }
    const auto size = std::min(static_cast<std::size_t>(n), rx_.size());
    const CodecError e = static_cast<std::size_t>(n) > kMaxDatagramBytes
                             ? CodecError::Oversize
                             : decode(std::span<const std::uint8_t>(rx_.data(), size), in_);
    if (e != CodecError::None) {
      // Garbage, a command message, a wrong identifier: no answer (§3), and no fresh message
      // for the receive timeout either.
      ++stats_.invalid_dropped;
      stats_.last_codec_error = e;
      continue;
    }
    if (!robot_known_) {
      robot_addr_ = from;
      robot_known_ = true;
    }
    ++accepted;
    const bool this_due = process(in_);
    due = due || this_due;
  }
  if (accepted > 1) stats_.stale_skipped += accepted - 1;
  return due;
}

bool FriRobot::process(const FRIMonitoringMessage& m) {
  last_valid_time_ = now();
  ++stats_.monitoring_received;
  sequence_ = m.header().sequencecounter();
  stats_.last_monitoring_sequence = sequence_;

  // Missing connectionInfo decodes as IDLE / POOR in the SDK (§4.1); scalars reset per message.
  const ConnectionInfo& c = m.connectioninfo();
  const FRISessionState state = m.has_connectioninfo() ? c.sessionstate() : IDLE;
  quality_ = m.has_connectioninfo() ? c.quality() : POOR;
  announced_period_ms_ = c.sendperiod();
  announced_multiplier_ = c.receivemultiplier();
  stats_.quality = quality_;
  if (commanding_) ++stats_.commanding_quality[static_cast<std::size_t>(quality_) & 3u];
  if (state != session_ && stats_.transition_count < FriStats::kMaxTransitions)
    stats_.transitions[static_cast<std::size_t>(stats_.transition_count++)] = {
        static_cast<std::uint8_t>(session_), static_cast<std::uint8_t>(state)};
  session_ = state;
  stats_.states_visited |= 1u << state;

  safety_ = m.robotinfo().safetystate();  // 0 = NORMAL_OPERATION when absent, as in the SDK
  // Vectors keep their last values when a message omits them, as the SDK's buffers do (§2).
  if (m.has_monitordata()) {
    const MessageMonitorData& d = m.monitordata();
    if (d.has_measuredjointposition()) {
      get_joint_values(d.measuredjointposition(), measured_.data());
      has_measured_ = true;
    }
    if (d.has_commandedjointposition()) {
      get_joint_values(d.commandedjointposition(), commanded_.data());
      has_commanded_ = true;
    }
    if (d.has_measuredtorque()) get_joint_values(d.measuredtorque(), torque_.data());
    if (d.has_externaltorque()) {
      get_joint_values(d.externaltorque(), external_.data());
      has_external_ = true;
    }
    if (d.has_timestamp()) {
      stamp_sec_ = d.timestamp().sec();
      stamp_nanosec_ = d.timestamp().nanosec();
      const double t = static_cast<double>(d.timestamp().sec()) + 1e-9 * static_cast<double>(d.timestamp().nanosec());
      if (stamp0_ < 0.0) stamp0_ = t;
      stamp_ = t - stamp0_;
      has_stamp_ = true;
    }
  }
  // The IPO setpoint must come in every commanding message (the SDK throws otherwise, §7).
  has_ipo_ = m.has_ipodata() && m.ipodata().has_jointposition();
  if (has_ipo_) get_joint_values(m.ipodata().jointposition(), ipo_.data());
  command_mode_ = m.ipodata().clientcommandmode();
  // Requested frames (§4.1): the configured ones by name; any other fails the run below.
  const char* unknown_frame = nullptr;
  requested_count_ = 0;
  for (const Transformation& t : m.requestedtransformations()) {
    int found = -1;
    for (std::size_t f = 0; f < opt_.transformations.size(); ++f)
      if (t.name() == opt_.transformations[f].name) found = static_cast<int>(f);
    if (found < 0) unknown_frame = t.name().c_str();
    else if (requested_count_ < kMaxTransformations) requested_[static_cast<std::size_t>(requested_count_++)] = found;
  }
  const ClientCommandMode expected = opt_.command_mode == FriCommandMode::Torque   ? TORQUE
                                     : opt_.command_mode == FriCommandMode::Wrench ? WRENCH
                                                                                   : POSITION;
  const bool mode_mismatch = (state == COMMANDING_WAIT || state == COMMANDING_ACTIVE) &&
                             m.ipodata().has_clientcommandmode() && command_mode_ != expected;

  // Receive multiplier (§8): count non-IDLE messages, answer on reaching N, then restart.
  bool due = false;
  if (state != IDLE) {
    session_started_ = true;
    const std::uint32_t n = std::max<std::uint32_t>(1, announced_multiplier_);
    if (++multiplier_count_ >= n) {
      multiplier_count_ = 0;
      due = true;
    }
  }

  if (unknown_frame != nullptr && status_ == RobotStatus::Ok) {
    fail(RobotStatus::Fault,
         "the robot controller requests transformation '%s', which the scenario's fri.transformations does "
         "not provide", unknown_frame);
  } else if (mode_mismatch) {
    fail(RobotStatus::Fault,
         "the robot controller announces clientCommandMode %s, the scenario's fri.command_mode is %s (the "
         "robot would ignore what the client sends; facts sheet section 7)",
         ClientCommandMode_Name(command_mode_).c_str(), ClientCommandMode_Name(expected).c_str());
  } else if (!commanding_) {
    if (state == IDLE && session_started_)
      fail(RobotStatus::ConnectionLost,
           "the robot controller closed the FRI session (IDLE) before commanding began");
    else if (state != IDLE && announced_period_ms_ != 0 &&
             announced_period_ms_ != static_cast<std::uint32_t>(opt_.send_period_ms))
      fail(RobotStatus::Fault,
           "the robot controller announces a send period of %u ms, the scenario's fri.send_period_ms "
           "is %d ms (the loop would run at the wrong rate)",
           announced_period_ms_, opt_.send_period_ms);
    else if (state != IDLE && std::max<std::uint32_t>(1, announced_multiplier_) !=
                                  static_cast<std::uint32_t>(opt_.receive_multiplier))
      fail(RobotStatus::Fault,
           "the robot controller announces a receive multiplier of %u, the scenario's "
           "fri.receive_multiplier is %d",
           std::max<std::uint32_t>(1, announced_multiplier_), opt_.receive_multiplier);
    else if ((state == COMMANDING_WAIT || state == COMMANDING_ACTIVE) && !has_ipo_)
      fail(RobotStatus::Fault,
           "the robot controller sent %s without ipoData.jointPosition (required there, facts "
           "sheet section 7)",
           state_name(state));
  } else {
    if (safety_ != NORMAL_OPERATION)
      fail(RobotStatus::ConnectionLost, "safety stop: the robot controller announces %s",
           safety_name(safety_));
    else if (state == IDLE)
      fail(RobotStatus::ConnectionLost, "the robot controller closed the FRI session (IDLE) while commanding");
    else if (state != COMMANDING_ACTIVE)
      fail(RobotStatus::ConnectionLost,
           "the robot controller left COMMANDING_ACTIVE for %s: it ended or aborted the overlay motion",
           state_name(state));
    else if (quality_ < GOOD)
      fail(RobotStatus::ConnectionLost,
           "connection quality %s is below GOOD while commanding (the controller aborts the overlay)",
           quality_name(quality_));
    else if (!has_ipo_)
      fail(RobotStatus::Fault,
           "the robot controller sent COMMANDING_ACTIVE without ipoData.jointPosition (facts sheet "
           "section 7)");
  }
  return due;
}

RobotStatus FriRobot::read(RobotState& state) {
  if (status_ != RobotStatus::Ok) return status_;
  if (started_ < 0.0) started_ = now();
  if (pending_) {
    // write() did not come for the previous message (a dropped command in the loop's fault
    // injection): answer now, the previous velocity continuing, as the simulated robots do.
    ++stats_.answers_without_write;
    answer(last_velocity_.data());
  }
  for (;;) {
    double deadline = started_ + opt_.connect_timeout;
    if (last_valid_time_ >= 0.0)
      deadline = commanding_ ? last_valid_time_ + opt_.receive_timeout
                             : std::min(deadline, last_valid_time_ + opt_.receive_timeout);
    if (!wait_readable(deadline)) {
      if (!session_started_ && last_valid_time_ < 0.0)
        return fail(RobotStatus::ConnectionLost,
                    "no monitoring message from the robot controller (%s) within %.1f s on UDP port %d",
                    robot_known_ ? "configured address" : "any address", opt_.connect_timeout, local_port_);
      if (!commanding_ && now() >= started_ + opt_.connect_timeout)
        return fail(RobotStatus::ConnectionLost,
                    "the FRI session did not reach COMMANDING_ACTIVE within %.1f s (now %s); start "
                    "the robot application's FRI overlay motion",
                    opt_.connect_timeout, state_name(session_));
      return fail(RobotStatus::ConnectionLost,
                  "no valid monitoring message from the robot controller for %.1f ms (receive "
                  "timeout; last state %s, sequence %u)",
                  1e3 * (now() - last_valid_time_), state_name(session_), sequence_);
    }
    if (status_ != RobotStatus::Ok) return status_;
    const bool due = drain();
    if (status_ != RobotStatus::Ok) {
      // The controller may still expect an answer to the newest message: per its state, with
      // the target held (§7).
      if (due && status_ == RobotStatus::ConnectionLost && session_ != IDLE) {
        pending_ = true;
        answer(last_velocity_.data());
      }
      return status_;
    }
    if (!due) continue;
    if (session_ == COMMANDING_ACTIVE) {
      if (!commanding_) {
        // The overlay starts from the robot's own interpolator setpoint (§4.6, §7).
        target_ = ipo_;
        last_velocity_.fill(0.0);
        commanding_ = true;
      }
      pending_ = true;
      fill_state(state);
      return RobotStatus::Ok;
    }
    // Monitoring or commanding-wait before the run: answered here, as the SDK's LBRClient does.
    pending_ = true;
    answer(nullptr);
  }
}

RobotStatus FriRobot::write(const RobotCommand& command) {
  if (status_ != RobotStatus::Ok) return status_;
  if (!pending_) return RobotStatus::Ok;  // nothing due: the next read() brings the next message
  if (command.dtheta_desired.size() != kJoints) {
    fail(RobotStatus::Fault, "the command has %d joint velocities, the LBR 7",
         static_cast<int>(command.dtheta_desired.size()));
    answer(last_velocity_.data());
    return status_;
  }
  for (int i = 0; i < kJoints; ++i) {
    if (!std::isfinite(command.dtheta_desired[i])) {
      fail(RobotStatus::Fault, "the command's velocity of joint %d is not finite", i + 1);
      break;
    }
  }
  model_to_controller(model_.arm, command.dtheta_desired, last_velocity_);  // model -> KUKA convention
  if (opt_.command_mode == FriCommandMode::Torque && command.tau_feedforward.size() == kJoints && !holding_) {
    set_joint_torque(command.tau_feedforward);
    feedforward_ = true;
  }
  answer(last_velocity_.data());
  return status_;
}

void FriRobot::stop() {
  holding_ = true;
  last_velocity_.fill(0.0);
  // The loop's torques end with its commands: the robot holds on its impedance alone.
  if (feedforward_) torque_wire_.fill(0.0);
  if (pending_) answer(last_velocity_.data());
}

void FriRobot::answer(const double* velocity) {
  pending_ = false;
  switch (session_) {
    case MONITORING_WAIT:
    case MONITORING_READY:
      // The SDK's LBRClient echoes the controller's commanded position (§7). Before the
      // controller ever sent one, ours echoes the measured position (the SDK would send
      // whatever its buffer held).
      send_positions(has_commanded_ ? commanded_.data() : measured_.data());
      break;
    case COMMANDING_WAIT:
      send_positions(ipo_.data());  // an exact echo of the IPO setpoint (§7)
      break;
    case COMMANDING_ACTIVE:
      if (commanding_)
        answer_commanding(velocity);
      else
        send_positions(ipo_.data());
      break;
    default:  // IDLE: never answered (§7)
      break;
  }
}

void FriRobot::answer_commanding(const double* velocity) {
  // The time this command stands for: the controller's period times the multiplier (§8, §9).
  const double period_ms = announced_period_ms_ != 0 ? announced_period_ms_ : opt_.send_period_ms;
  const double dt = 1e-3 * period_ms * std::max<std::uint32_t>(1, announced_multiplier_);
  bool velocity_clamped = false, position_clamped = false;
  for (std::size_t k = 0; k < static_cast<std::size_t>(kJoints); ++k) {
    double step = (holding_ || velocity == nullptr || !std::isfinite(velocity[k])) ? 0.0 : velocity[k] * dt;
    const double max_step = std::min(vmax_[k] * dt, opt_.max_step);
    if (step > max_step || step < -max_step) {
      // Reported only beyond rounding: the HIL controller scales its velocities to exactly
      // the data-sheet limit, which lands an ulp either side.
      velocity_clamped = velocity_clamped || std::abs(step) > max_step * (1.0 + 1e-9);
      step = std::clamp(step, -max_step, max_step);
    }
    // A target already outside the band (the IPO setpoint at entry, say) may not move further
    // out, but is not pulled in by a jump either.
    const double lo = std::min(lo_[k], target_[k]), hi = std::max(hi_[k], target_[k]);
    double next = target_[k] + step;
    if (next < lo || next > hi) {
      next = std::clamp(next, lo, hi);
      position_clamped = true;
    }
    target_[k] = next;
  }
  flags_ = (velocity_clamped ? kFaultVelocityLimited : 0u) | (position_clamped ? kFaultJointLimitMargin : 0u);
  if (velocity_clamped) ++stats_.velocity_clamped;
  if (position_clamped) ++stats_.position_clamped;
  send_positions(target_.data());
}

void FriRobot::send_positions(const double* q) {
  MessageHeader* h = out_.mutable_header();
  h->set_messageidentifier(kCommandMessageId);
  h->set_sequencecounter(static_cast<std::uint32_t>(stats_.commands_sent));  // wraps as uint32 (§8)
  h->set_reflectedsequencecounter(sequence_);
  MessageCommandData* c = out_.mutable_commanddata();
  c->Clear();  // the SDK clears every has_ flag before each callback (§7); storage is kept
  set_joint_values(*c->mutable_jointposition(), q);
  // TORQUE and WRENCH modes send their values besides the positions in CW and CA, as the SDK's
  // torque and wrench examples do (the controller checks them against the mode, §7).
  if (session_ == COMMANDING_WAIT || session_ == COMMANDING_ACTIVE) {
    if (opt_.command_mode == FriCommandMode::Torque) {
      set_joint_values(*c->mutable_jointtorque(), torque_wire_.data());
    } else if (opt_.command_mode == FriCommandMode::Wrench) {
      auto* e = c->mutable_cartesianwrenchfeedforward()->mutable_element();
      e->Resize(kMaxCartesianElements, 0.0);
      for (int i = 0; i < kMaxCartesianElements; ++i) e->Set(i, opt_.wrench[static_cast<std::size_t>(i)]);
    }
  }
  // The requested frames, stamped with the monitoring message's time (§4.7, §5.2).
  for (int r = 0; r < requested_count_; ++r) {
    const auto f = static_cast<std::size_t>(requested_[static_cast<std::size_t>(r)]);
    Transformation* t = c->add_commandedtransformations();
    t->set_name(opt_.transformations[f].name);
    auto* mat = t->mutable_matrix();
    mat->Resize(kMaxMatrixElements, 0.0);
    for (int i = 0; i < kMaxMatrixElements; ++i) mat->Set(i, frame_wire_[f][static_cast<std::size_t>(i)]);
    t->mutable_timestamp()->set_sec(stamp_sec_);
    t->mutable_timestamp()->set_nanosec(stamp_nanosec_);
  }
  CodecError e = CodecError::None;
  const std::size_t n = encode(out_, tx_, e);
  if (n == 0) {
    fail(RobotStatus::Fault, "encoding the command failed: %s", to_string(e));
    return;
  }
  const ssize_t sent = sendto(fd_, tx_.data(), n, 0, reinterpret_cast<const sockaddr*>(&robot_addr_),
                              sizeof robot_addr_);
  if (sent == static_cast<ssize_t>(n)) {
    ++stats_.commands_sent;  // counts messages actually sent (§8)
    stats_.transformations_sent += static_cast<std::uint64_t>(requested_count_);
    stats_.last_reflected = sequence_;
  } else {
    ++stats_.send_errors;
  }
}

void FriRobot::set_joint_torque(const VectorJ& tau) {
  if (tau.size() != kJoints) return;
  model_to_controller(model_.arm, tau, torque_wire_);  // torques move and flip with their joints
}

void FriRobot::set_wrench(const std::array<double, 6>& wrench) { opt_.wrench = wrench; }

void FriRobot::fill_state(RobotState& s) {
  s.t = has_stamp_ ? stamp_ : now() - started_;
  s.theta_measured.resize(kJoints);
  s.theta_commanded.resize(kJoints);
  s.tau_measured.resize(kJoints);
  // KUKA -> model; torques move and flip with their joints.
  const Arm& arm = model_.arm;
  controller_to_model(arm, measured_, s.theta_measured);
  controller_to_model(arm, has_commanded_ ? commanded_ : target_, s.theta_commanded);
  controller_to_model(arm, torque_, s.tau_measured);
  s.tau_external.resize(has_external_ ? kJoints : 0);
  if (has_external_) controller_to_model(arm, external_, s.tau_external);
  forward_kinematics(model_, data_, s.theta_measured);
  ee_in_base(data_, s.R_base_flange, s.r_flange_base);
}

}  // namespace spacehil
