#include "spacehil/fri/fri_controller.hpp"

#include "spacehil/util/clock.hpp"
#include "spacehil/util/realtime.hpp"

#include <arpa/inet.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace spacehil::fri {
namespace {

constexpr std::size_t kDelayLineCapacity = 256;  // datagrams held back per direction
constexpr std::size_t kEventCapacity = 1024;
constexpr std::size_t kTransformationLogCapacity = 8192;  // records between two drains
constexpr int kMaxDatagramsPerCycle = 256;       // a flood cannot starve the cycle
// A client sequence counter this far behind its newest one is a restarted client (a new
// ClientApplication starts again at 0, section 8), not a reordered old datagram.
constexpr std::int32_t kRestartGap = 1000;
// The real-time loop catches up after a stall of up to this many periods, re-anchors after a
// longer one.
constexpr double kReanchorPeriods = 5.0;

// Enum names for messages: protobuf's generated tables (the schema's names, section 6).
const char* state_name(int s) { return FRISessionState_Name(static_cast<FRISessionState>(s)).c_str(); }
const char* quality_name(int q) { return FRIConnectionQuality_Name(static_cast<FRIConnectionQuality>(q)).c_str(); }
const char* safety_name(int s) { return SafetyState_Name(static_cast<SafetyState>(s)).c_str(); }

sockaddr_in resolve_client(const FriControllerOptions& o) {
  validate(o);
  return resolve_ipv4(o.client_host, o.client_port);
}

// Section 1: by default send FROM the client's port number; a loopback client holds that port
// itself, so then the next one.
int local_port_for(const FriControllerOptions& o, const sockaddr_in& client) {
  if (o.local_port >= 0) return o.local_port;
  return is_loopback(client) ? o.client_port + 1 : o.client_port;
}

void fill7(google::protobuf::RepeatedField<int>* field, int value) {
  field->Resize(kJoints, value);
  for (int i = 0; i < kJoints; ++i) field->Set(i, value);
}

}  // namespace

std::vector<FriIo> example_ios() {
  return {{"FRI.In_Bool_Clock_Enabled", BOOLEAN, INPUT, 1.0},
          {"FRI.Out_Analog_Deci_Seconds", ANALOG, OUTPUT, 0.0},
          {"FRI.Out_Integer_Seconds", DIGITAL, OUTPUT, 0.0}};
}

void validate(const FriControllerOptions& o) {
  auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
  if (o.client_port < 1 || o.client_port > 65535)
    bad("client port " + std::to_string(o.client_port) + " is outside 1..65535");
  if (o.local_port < -1 || o.local_port > 65535)
    bad("local port " + std::to_string(o.local_port) + " is outside 0..65535");
  if (o.local_port < 0 && o.client_port == 65535)
    bad("client port 65535 leaves no default local port; give --local-port");
  if (o.client_host.empty()) bad("client host is empty");
  if (o.send_period_ms < 1 || o.send_period_ms > 100)
    bad("send period " + std::to_string(o.send_period_ms) + " ms is outside 1..100 ms (facts sheet section 9)");
  if (o.receive_multiplier < 1 || o.receive_multiplier > 100)
    bad("receive multiplier " + std::to_string(o.receive_multiplier) + " is outside 1..100");
  if (!(o.max_step > 0.0)) bad("max step must be > 0 rad");
  if (o.commanding_wait_answers < 1) bad("commanding_wait_answers must be >= 1");
  if (!(o.commanding_wait_timeout > 0.0) || !std::isfinite(o.commanding_wait_timeout))
    bad("commanding_wait_timeout must be > 0 s");
  if (!(o.echo_tolerance >= 0.0)) bad("echo_tolerance must be >= 0 rad");
  if (o.idle_announcements < 1) bad("idle_announcements must be >= 1");
  validate(o.quality);
  validate(o.faults);
  if (o.ios.size() > 10) bad("at most 10 FRI IOs (facts sheet section 4.5), not " + std::to_string(o.ios.size()));
  for (std::size_t i = 0; i < o.ios.size(); ++i) {
    const FriIo& io = o.ios[i];
    if (io.name.empty() || io.name.size() > 63 || io.name.find('.') == std::string::npos)
      bad("FRI IO name '" + io.name + "' must be 'Group.IO' with at most 63 characters");
    for (std::size_t j = 0; j < i; ++j)
      if (o.ios[j].name == io.name) bad("FRI IO '" + io.name + "' is listed twice");
    if (io.type != ANALOG && !(io.value >= 0.0 && io.value == std::floor(io.value)))
      bad("FRI IO '" + io.name + "': a BOOLEAN or DIGITAL value must be a non-negative integer");
    if (io.type == BOOLEAN && io.value > 1.0) bad("FRI IO '" + io.name + "': a BOOLEAN value is 0 or 1");
  }
  // Command modes, as Sunrise checks them when the overlay is created: TORQUE only under joint
  // impedance control, WRENCH only under Cartesian impedance (the SDK's LBRCommand::setTorque /
  // setWrench documentation); POSITION under any of the three.
  if (o.command_mode != POSITION && o.command_mode != TORQUE && o.command_mode != WRENCH)
    bad("client command mode " + ClientCommandMode_Name(o.command_mode) + " is not emulated (POSITION, TORQUE or WRENCH)");
  if (o.control_mode != POSITION_CONTROLMODE && o.control_mode != JOINT_IMPEDANCE_CONTROLMODE &&
      o.control_mode != CARTESIAN_IMPEDANCE_CONTROLMODE)
    bad("control mode " + ControlMode_Name(o.control_mode) + " is not emulated (position, joint impedance or Cartesian impedance)");
  if (o.command_mode == TORQUE && o.control_mode != JOINT_IMPEDANCE_CONTROLMODE)
    bad("client command mode TORQUE needs joint impedance control (Sunrise refuses the overlay under " +
        ControlMode_Name(o.control_mode) + ")");
  if (o.command_mode == WRENCH && o.control_mode != CARTESIAN_IMPEDANCE_CONTROLMODE)
    bad("client command mode WRENCH needs Cartesian impedance control (Sunrise refuses the overlay under " +
        ControlMode_Name(o.control_mode) + ")");
  if (o.command_mode == TORQUE && o.send_period_ms * o.receive_multiplier > 5)
    bad("client command mode TORQUE needs a command at least every 5 ms (KUKA's torque example, facts sheet "
        "section 9); send period x receive multiplier is " + std::to_string(o.send_period_ms * o.receive_multiplier) + " ms");
  if (o.transformations.size() > static_cast<std::size_t>(kMaxTransformations))
    bad("at most " + std::to_string(kMaxTransformations) + " requested transformations (the SDK holds 5), not " +
        std::to_string(o.transformations.size()));
  for (std::size_t i = 0; i < o.transformations.size(); ++i) {
    const std::string& t = o.transformations[i];
    if (t.empty() || t.size() > kMaxNameChars)
      bad("transformation name '" + t + "' must have 1..63 characters");
    for (std::size_t j = 0; j < i; ++j)
      if (o.transformations[j] == t) bad("transformation '" + t + "' is requested twice");
  }
  if (!(o.diagnosis_after > 0.0) || !std::isfinite(o.diagnosis_after)) bad("diagnosis_after must be > 0 s");
  if (!(o.diagnosis_interval > 0.0) || !std::isfinite(o.diagnosis_interval)) bad("diagnosis_interval must be > 0 s");
}

ControlMode default_control_mode(ClientCommandMode mode) {
  switch (mode) {
    case TORQUE: return JOINT_IMPEDANCE_CONTROLMODE;
    case WRENCH: return CARTESIAN_IMPEDANCE_CONTROLMODE;
    default: return POSITION_CONTROLMODE;
  }
}

const char* to_string(FriAbortReason r) {
  switch (r) {
    case FriAbortReason::Quality: return "connection quality fell below GOOD";
    case FriAbortReason::SafetyStop: return "safety stop";
    case FriAbortReason::NoEcho: return "the client did not echo the IPO setpoint in COMMANDING_WAIT";
    case FriAbortReason::SessionClosed: return "session closed";
    case FriAbortReason::CommandMode: return "the client's command does not fit the announced client command mode";
  }
  return "?";
}

std::string describe(const FriEvent& e) {
  char buf[480];
  switch (e.type) {
    case FriEventType::StateChanged:
      std::snprintf(buf, sizeof buf, "session %s -> %s", state_name(e.a), state_name(e.b));
      break;
    case FriEventType::QualityChanged:
      std::snprintf(buf, sizeof buf, "quality %s -> %s", quality_name(e.a), quality_name(e.b));
      break;
    case FriEventType::OverlayRequested:
      std::snprintf(buf, sizeof buf, "overlay requested%s",
                    e.a == 2 ? " again (retry after the abort)" : e.a ? " (waiting for quality GOOD)" : "");
      break;
    case FriEventType::OverlayStarted: std::snprintf(buf, sizeof buf, "overlay running"); break;
    case FriEventType::OverlayEnded: std::snprintf(buf, sizeof buf, "overlay ended; holding position"); break;
    case FriEventType::OverlayAborted:
      if (static_cast<FriAbortReason>(e.a) == FriAbortReason::CommandMode) {
        static const char* const what[] = {
            "?", "jointTorque is missing", "cartesianWrenchFeedForward is missing",
            "it carries jointTorque", "it carries cartesianWrenchFeedForward"};
        const char* mode = ClientCommandMode_Name(static_cast<ClientCommandMode>(e.c)).c_str();
        std::snprintf(buf, sizeof buf,
                      "overlay ABORTED: the client's command does not fit clientCommandMode %s: %s "
                      "(%s wants jointPosition%s in COMMANDING_WAIT and _ACTIVE, facts sheet section 7); "
                      "holding position",
                      mode, what[std::min(e.b, 4)], mode,
                      e.c == TORQUE ? " + jointTorque" : e.c == WRENCH ? " + cartesianWrenchFeedForward" : " only");
      } else {
        std::snprintf(buf, sizeof buf, "overlay ABORTED: %s; holding position (start it again with 'start')",
                      to_string(static_cast<FriAbortReason>(e.a)));
      }
      break;
    case FriEventType::TorqueClamped:
      std::snprintf(buf, sizeof buf,
                    "commanded joint torque clamped to the data-sheet limits (joint mask 0x%02x; further ones counted)", e.a);
      break;
    case FriEventType::TransformationReceived:
      std::snprintf(buf, sizeof buf, "transformation '%s' provided by the client (translation %.3f, %.3f, %.3f mm)",
                    e.text, e.x, e.y, e.z);
      break;
    case FriEventType::TransformationRejected:
      std::snprintf(buf, sizeof buf, "transformation '%s' from the client rejected: %s (further ones counted)", e.text,
                    e.a == 0 ? "not requested" : "not 12 finite values (3x4 row-major)");
      break;
    case FriEventType::Diagnosis: {
      const std::string client = to_string(e.addr);
      switch (static_cast<FriDiagnosis>(e.a)) {
        case FriDiagnosis::NoDatagram:
          if (e.x < 0.0)
            std::snprintf(buf, sizeof buf,
                          "no datagram from the client since the session opened (%.1f s ago); expected from %s",
                          e.y, client.c_str());
          else
            std::snprintf(buf, sizeof buf,
                          "no datagram from the client since t = %.3f s (%.1f s ago; %d answers before): has it "
                          "stopped or crashed?", e.x, e.y, e.b);
          break;
        case FriDiagnosis::Foreign: {
          const std::string from = to_string(e.local);
          std::snprintf(buf, sizeof buf,
                        "datagrams arrive from %s but the client is configured as %s (%d lately%s): start the "
                        "test-bed with --client-host/--port of the client, or make the client answer from the "
                        "port it listens on", from.c_str(), client.c_str(), e.b,
                        e.c ? ", valid FRI command messages" : ", not FRI command messages");
          break;
        }
        case FriDiagnosis::Unreachable:
          if (e.c == 2)
            std::snprintf(buf, sizeof buf,
                          "nothing accepts our datagrams at %s (ICMP port unreachable, %d lately), yet UDP port %d is "
                          "held on this host: the client filters on the controller's address (a client given a "
                          "host accepts only datagrams from <host>:<its own port>; we send from port %d): run it "
                          "without a host, or give the test-bed --local-port %d",
                          client.c_str(), e.b, ntohs(e.addr.sin_port), ntohs(e.local.sin_port), ntohs(e.addr.sin_port));
          else
            std::snprintf(buf, sizeof buf,
                          "nothing accepts our datagrams at %s (ICMP port unreachable, %d lately)%s: the client is "
                          "not running, has crashed, or listens on another port (--port)",
                          client.c_str(), e.b, e.c == 1 ? "; nothing is bound to that port on this host" : "");
          break;
        case FriDiagnosis::Late:
          std::snprintf(buf, sizeof buf,
                        "answers arrive but late by %.2f ms (window %.2f ms): %d %% on time over the quality window "
                        "of %.2f s; make the client answer faster or raise --answer-deadline-ms",
                        1e3 * e.x, 1e3 * e.y, e.b, e.z);
          break;
        case FriDiagnosis::Lossy:
          std::snprintf(buf, sizeof buf,
                        "answers arrive on time but too few: %d %% of the expected ones over the quality window of "
                        "%.2f s (loss on the link, or a client that skips messages)", e.b, e.z);
          break;
      }
      break;
    }
    case FriEventType::OverlayRefused:
      std::snprintf(buf, sizeof buf, "overlay refused: safety stop active (release it first)");
      break;
    case FriEventType::SafetyStop:
      std::snprintf(buf, sizeof buf, "safety stop: %s; motion stopped", safety_name(e.a));
      break;
    case FriEventType::SafetyReleased: std::snprintf(buf, sizeof buf, "safety stop released"); break;
    case FriEventType::CommandClamped:
      std::snprintf(buf, sizeof buf, "command clamped to the robot's limits (joint mask 0x%02x)", e.a);
      break;
    case FriEventType::ForeignDatagram:
      std::snprintf(buf, sizeof buf, "datagram from a foreign address dropped (further ones counted)");
      break;
    case FriEventType::InvalidDatagram:
      std::snprintf(buf, sizeof buf, "invalid command message dropped: %s (further ones counted)",
                    to_string(static_cast<CodecError>(e.a)));
      break;
  }
  char out[540];
  std::snprintf(out, sizeof out, "[%9.3f s, seq %u] %s", e.t, e.sequence, buf);
  return out;
}

FriController::FriController(MujocoTestbed& robot, const FriControllerOptions& options,
                             const RobotApplicationOptions& application)
    : robot_(robot),
      options_(options),
      app_(application),
      period_(1e-3 * options.send_period_ms),
      client_(resolve_client(options)),
      socket_(local_port_for(options, client_)),
      fault_out_(options.faults.to_client, options.faults.seed),
      fault_in_(options.faults.from_client, options.faults.seed ^ 0x9e3779b97f4a7c15ull),
      out_line_(kDelayLineCapacity),
      in_line_(kDelayLineCapacity),
      quality_monitor_(1e-3 * options.send_period_ms, options.receive_multiplier, options.quality),
      events_(kEventCapacity),
      transformation_log_(kTransformationLogCapacity),
      external_(robot.model()) {
  const Arm& arm = robot.model().arm;
  if (arm.n != kJoints)
    throw std::invalid_argument("FRI controller: the arm has " + std::to_string(arm.n) +
                                " joints; FRI's LBR messages carry exactly 7 (facts sheet section 2)");
  const double t_cmd = command_period();
  robot_.set_servo_law(options.control_mode == JOINT_IMPEDANCE_CONTROLMODE       ? ServoLaw::JointImpedance
                       : options.control_mode == CARTESIAN_IMPEDANCE_CONTROLMODE ? ServoLaw::CartesianImpedance
                                                                                 : ServoLaw::Position,
                       options.impedance);
  torque_max_.resize(kJoints);
  tau_cmd_ = VectorJ::Zero(kJoints);
  zero_j_ = VectorJ::Zero(kJoints);
  for (int i = 0; i < kJoints; ++i) torque_max_[i] = arm.links[i].limits.torque_max;
  // Requested frames: names written once (the message keeps them), section 4.1.
  for (const std::string& name : options.transformations)
    monitoring_.add_requestedtransformations()->set_name(name);
  transformation_count_.assign(options.transformations.size(), 0);
  latest_.assign(options.transformations.size(), FriTransformationRecord{});
  q_min_.resize(kJoints);
  q_max_.resize(kJoints);
  step_max_.resize(kJoints);
  for (int i = 0; i < kJoints; ++i) {
    const JointLimits& L = arm.links[i].limits;
    q_min_[i] = L.position_min + MujocoTestbed::kSoftLimitMargin;
    q_max_[i] = L.position_max - MujocoTestbed::kSoftLimitMargin;
    step_max_[i] = std::min(L.velocity_max * t_cmd, options.max_step);
  }
  // The IO list: names, types and directions are written once (the message keeps them).
  io_values_.reserve(options.ios.size());
  for (const FriIo& io : options.ios) {
    FriIOValue* v = monitoring_.mutable_monitordata()->add_readiorequest();
    v->set_name(io.name);
    v->set_type(io.type);
    v->set_direction(io.direction);
    io_values_.push_back(io.value);
  }
  ipo_ = robot.theta_cmd();
  commanded_ = ipo_;
  command_in_ = ipo_;
  target_ = ipo_;
  state_sample_.theta_measured = VectorJ::Zero(kJoints);
  state_sample_.theta_commanded = VectorJ::Zero(kJoints);
  state_sample_.tau_measured = VectorJ::Zero(kJoints);

  // Warm-up: one monitoring message with every field, and one command with every vector
  // decoded, so that the messages own their storage before the first cycle.
  FRICommandMessage c;
  c.mutable_header()->set_messageidentifier(kCommandMessageId);
  c.mutable_header()->set_sequencecounter(0);
  c.mutable_header()->set_reflectedsequencecounter(0);
  double zeros[kJoints] = {};
  set_joint_values(*c.mutable_commanddata()->mutable_jointposition(), zeros);
  set_joint_values(*c.mutable_commanddata()->mutable_jointtorque(), zeros);
  for (int i = 0; i < 6; ++i) c.mutable_commanddata()->mutable_cartesianwrenchfeedforward()->add_element(0.0);
  for (int k = 0; k < kMaxTransformations; ++k) {
    Transformation* t = c.mutable_commanddata()->add_commandedtransformations();
    t->set_name(std::string(kMaxNameChars, 'x'));
    for (int i = 0; i < kMaxMatrixElements; ++i) t->add_matrix(0.0);
    t->mutable_timestamp()->set_sec(0);
    t->mutable_timestamp()->set_nanosec(0);
  }
  for (const FriIo& io : options.ios) {
    FriIOValue* w = c.mutable_commanddata()->add_writeiorequest();
    w->set_name(io.name);
    w->set_type(io.type);
    w->set_direction(io.direction);
  }
  CodecError err = CodecError::None;
  const std::size_t n = encode(c, std::span<std::uint8_t>(out_buf_, sizeof out_buf_), err);
  if (n == 0 || decode(std::span<const std::uint8_t>(out_buf_, n), command_) != CodecError::None)
    throw std::logic_error("FRI controller: warm-up command did not round-trip");
  if (decode(std::span<const std::uint8_t>(out_buf_, n), foreign_command_) != CodecError::None)
    throw std::logic_error("FRI controller: warm-up command did not round-trip");
  robot_.read(state_sample_);
}

void FriController::emit(FriEventType type, int a, int b, int c) {
  FriEvent e;
  e.type = type;
  e.a = a;
  e.b = b;
  e.c = c;
  push_event(e);
}

void FriController::push_event(const FriEvent& event) {
  FriEvent e = event;
  e.sequence = sequence_;
  e.t = now_ - t_open_;
  (void)events_.try_push(e);  // a full queue loses the report, never blocks the cycle
}

void FriController::set_state(FRISessionState s) {
  if (s == state_) return;
  emit(FriEventType::StateChanged, state_, s);
  state_ = s;
  t_state_ = now_;
  counters_.state.store(s, std::memory_order_relaxed);
}

void FriController::open_session(double now) {
  now_ = now;
  t_open_ = now;
  t_state_ = now;
  closing_ = false;
  idle_sent_ = 0;
  set_state(MONITORING_WAIT);  // section 7: never IDLE first
}

void FriController::close_session() {
  if (closing_) return;
  if (state_ == COMMANDING_WAIT || state_ == COMMANDING_ACTIVE)
    end_overlay(false, FriAbortReason::SessionClosed, IDLE);
  overlay_pending_ = false;
  set_state(IDLE);
  closing_ = true;
}

void FriController::to_wire(const VectorJ& model, double* wire) const {
  model_to_controller(robot_.model().arm, model, wire);
}

void FriController::zero_mode_values() {
  if (options_.command_mode == TORQUE) robot_.write_joint_torque(zero_j_);
  if (options_.command_mode == WRENCH) robot_.write_wrench(Vector6d::Zero());
}

void FriController::hold_here() {
  // Freeze the servo's setpoint where it is now (the robot stops; no jump to a target ahead).
  zero_mode_values();
  commanded_ = robot_.theta_cmd();
  robot_.write_position(commanded_, period_);
  ipo_ = commanded_;
}

void FriController::end_overlay(bool aborted, FriAbortReason reason, FRISessionState next) {
  if (aborted) {
    hold_here();
    counters_.overlays_aborted.fetch_add(1, std::memory_order_relaxed);
    emit(FriEventType::OverlayAborted, static_cast<int>(reason), static_cast<int>(mode_problem_),
         options_.command_mode);
    if (app_.retry_after_abort && (reason == FriAbortReason::Quality || reason == FriAbortReason::NoEcho)) {
      overlay_pending_ = true;
      emit(FriEventType::OverlayRequested, 2);
    }
  } else {
    // The robot finishes the last commanded step and holds there: the new IPO setpoint; the
    // overlay's torques or wrench end with it.
    zero_mode_values();
    ipo_ = commanded_;
    counters_.overlays_ended.fetch_add(1, std::memory_order_relaxed);
    emit(FriEventType::OverlayEnded);
  }
  tracking_ = 0.0;
  set_state(next);
}

void FriController::receive(double now) {
  sockaddr_in from{};
  double arrival = 0.0;
  for (int k = 0; k < kMaxDatagramsPerCycle; ++k) {
    const long n = socket_.receive(in_buf_, sizeof in_buf_, from, arrival);
    if (n < 0) break;
    counters_.received.fetch_add(1, std::memory_order_relaxed);
    if (!same_endpoint(from, client_)) {
      // Only the configured client may command (a real cabinet talks to one FRI client).
      counters_.foreign.fetch_add(1, std::memory_order_relaxed);
      if (!foreign_reported_) emit(FriEventType::ForeignDatagram);
      foreign_reported_ = true;
      // For the diagnosis: who sends, and whether it is an FRI client answering us.
      ++foreign_interval_;
      foreign_from_ = from;
      if (n > 0 && static_cast<std::size_t>(n) <= kMaxDatagramBytes &&
          decode(std::span<const std::uint8_t>(in_buf_, static_cast<std::size_t>(n)), foreign_command_) == CodecError::None)
        ++foreign_valid_interval_;
      continue;
    }
    last_client_datagram_ = arrival;
    double delay = 0.0;
    if (fault_in_.lose(delay)) {
      counters_.lost_from_client.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    const auto size = static_cast<std::size_t>(n);
    if (!fault_in_.active() || size > kMaxDatagramBytes) {
      handle_datagram(in_buf_, size, arrival);
    } else if (!in_line_.push(in_buf_, size, arrival, arrival + delay)) {
      counters_.delay_line_full.fetch_add(1, std::memory_order_relaxed);
    }
  }
  // Delayed answers arrive (for the controller) when their injected delay is over.
  while (const Datagram* d = in_line_.pop_due(now)) handle_datagram(d->bytes.data(), d->size, d->due);
}

void FriController::handle_datagram(const std::uint8_t* data, std::size_t size, double arrival) {
  CodecError err = decode(std::span<const std::uint8_t>(data, size), command_);
  if (err == CodecError::None && command_.has_commanddata() && command_.commanddata().has_jointposition()) {
    get_joint_values(command_.commanddata().jointposition(), command_wire_);
    for (double v : command_wire_)
      if (!std::isfinite(v)) err = CodecError::Malformed;
  }
  // TORQUE / WRENCH values (section 5.2): 7 torques, exactly 6 wrench elements, all finite.
  double torque[kJoints] = {}, wrench[kMaxCartesianElements] = {};
  if (err == CodecError::None && command_.has_commanddata()) {
    const MessageCommandData& cd = command_.commanddata();
    if (cd.has_jointtorque()) {
      get_joint_values(cd.jointtorque(), torque);
      for (double v : torque)
        if (!std::isfinite(v)) err = CodecError::Malformed;
    }
    if (cd.has_cartesianwrenchfeedforward()) {
      const CartesianVector& w = cd.cartesianwrenchfeedforward();
      if (w.element_size() != kMaxCartesianElements) err = CodecError::WrongVectorLength;
      for (int i = 0; i < w.element_size() && i < kMaxCartesianElements; ++i) {
        wrench[i] = w.element(i);
        if (!std::isfinite(wrench[i])) err = CodecError::Malformed;
      }
    }
  }
  if (err != CodecError::None) {
    counters_.invalid.fetch_add(1, std::memory_order_relaxed);
    if (!invalid_reported_) emit(FriEventType::InvalidDatagram, static_cast<int>(err));
    invalid_reported_ = true;
    return;
  }
  counters_.answers.fetch_add(1, std::memory_order_relaxed);
  const MessageHeader& h = command_.header();
  if (command_.has_commanddata() && command_.commanddata().commandedtransformations_size() > 0)
    take_transformations(arrival);
  const double latency = quality_monitor_.answered(h.reflectedsequencecounter(), arrival);
  if (latency >= 0.0) {
    latency_.add(latency);
    if (latency <= quality_monitor_.deadline()) counters_.on_time.fetch_add(1, std::memory_order_relaxed);
  } else {
    counters_.stale.fetch_add(1, std::memory_order_relaxed);
  }
  // The newest command by the client's own counter (uint32, wraps; section 8).
  const std::uint32_t seq = h.sequencecounter();
  const auto ahead = static_cast<std::int32_t>(seq - reflected_);
  if (have_command_ && ahead <= 0 && ahead > -kRestartGap) return;  // overtaken by a newer one
  reflected_ = seq;
  have_command_ = true;
  fresh_command_ = true;
  if (command_.has_commanddata() && command_.commanddata().writeiorequest_size() > 0) write_ios();
  fresh_has_position_ = command_.has_commanddata() && command_.commanddata().has_jointposition();
  fresh_has_torque_ = command_.has_commanddata() && command_.commanddata().has_jointtorque();
  fresh_has_wrench_ = command_.has_commanddata() && command_.commanddata().has_cartesianwrenchfeedforward();
  std::copy(torque, torque + kJoints, torque_wire_);
  std::copy(wrench, wrench + kMaxCartesianElements, wrench_wire_);
  // The fields of the announced mode and no others, in answers to CW and CA messages (section
  // 7; answers to earlier monitoring messages are the SDK's position echo).
  const bool answers_commanding = (state_ == COMMANDING_WAIT || state_ == COMMANDING_ACTIVE) &&
                                  static_cast<std::uint32_t>(h.reflectedsequencecounter() - cw_first_sequence_) < 0x80000000u;
  mode_problem_ = FriModeProblem::None;
  if (answers_commanding) {
    const ClientCommandMode mode = options_.command_mode;
    if (mode == TORQUE && !fresh_has_torque_) mode_problem_ = FriModeProblem::MissingTorque;
    else if (mode == WRENCH && !fresh_has_wrench_) mode_problem_ = FriModeProblem::MissingWrench;
    else if (mode != TORQUE && fresh_has_torque_) mode_problem_ = FriModeProblem::UnexpectedTorque;
    else if (mode != WRENCH && fresh_has_wrench_) mode_problem_ = FriModeProblem::UnexpectedWrench;
  }
  if (!fresh_has_position_) return;
  controller_to_model(robot_.model().arm, command_wire_, command_in_);
  // COMMANDING_WAIT: an answer to one of the CW messages that echoes the IPO setpoint (with the
  // mode's values besides).
  if (state_ == COMMANDING_WAIT && answers_commanding && mode_problem_ == FriModeProblem::None &&
      (command_in_ - ipo_).cwiseAbs().maxCoeff() <= options_.echo_tolerance)
    ++echoes_;
}

// commandedTransformations (section 5.2) of the requested names: logged with their time
// stamps; others rejected and counted.
void FriController::take_transformations(double arrival) {
  const MessageHeader& h = command_.header();
  for (const Transformation& tr : command_.commanddata().commandedtransformations()) {
    int index = -1;
    for (std::size_t i = 0; i < options_.transformations.size(); ++i)
      if (tr.name() == options_.transformations[i]) index = static_cast<int>(i);
    bool ok = index >= 0 && tr.matrix_size() == kMaxMatrixElements;
    for (int i = 0; ok && i < kMaxMatrixElements; ++i) ok = std::isfinite(tr.matrix(i));
    if (!ok) {
      counters_.transformations_rejected.fetch_add(1, std::memory_order_relaxed);
      if (!transformation_rejected_reported_) {
        FriEvent e;
        e.type = FriEventType::TransformationRejected;
        e.a = index < 0 ? static_cast<int>(FriTransformationProblem::NotRequested)
                        : static_cast<int>(FriTransformationProblem::BadMatrix);
        std::snprintf(e.text, sizeof e.text, "%s", tr.name().c_str());
        push_event(e);
      }
      transformation_rejected_reported_ = true;
      continue;
    }
    FriTransformationRecord r;
    r.t = arrival - t_open_;
    r.reflected = h.reflectedsequencecounter();
    r.client_sequence = h.sequencecounter();
    r.index = index;
    for (int i = 0; i < kMaxMatrixElements; ++i) r.matrix[i] = tr.matrix(i);
    r.has_timestamp = tr.has_timestamp();
    if (r.has_timestamp) {
      r.sec = tr.timestamp().sec();
      r.nanosec = tr.timestamp().nanosec();
    }
    const auto k = static_cast<std::size_t>(index);
    latest_[k] = r;
    if (transformation_count_[k]++ == 0) {
      FriEvent e;
      e.type = FriEventType::TransformationReceived;
      e.a = index;
      e.x = r.matrix[3];
      e.y = r.matrix[7];
      e.z = r.matrix[11];
      std::snprintf(e.text, sizeof e.text, "%s", tr.name().c_str());
      push_event(e);
    }
    counters_.transformations.fetch_add(1, std::memory_order_relaxed);
    if (!transformation_log_.try_push(r)) counters_.transformations_unlogged.fetch_add(1, std::memory_order_relaxed);
  }
}

// writeIORequest (section 5.2, rules of section 6): only OUTPUT IOs that we list, with the value
// field of their type and not the other one; anything else is rejected and counted.
void FriController::write_ios() {
  const auto& writes = command_.commanddata().writeiorequest();
  for (const FriIOValue& w : writes) {
    bool ok = false;
    for (std::size_t i = 0; i < options_.ios.size(); ++i) {
      const FriIo& io = options_.ios[i];
      if (w.name() != io.name) continue;
      if (io.direction != OUTPUT || w.type() != io.type) break;
      if (io.type == ANALOG) {
        if (!w.has_analogvalue() || w.has_digitalvalue() || !std::isfinite(w.analogvalue())) break;
        io_values_[i] = w.analogvalue();
      } else {
        if (!w.has_digitalvalue() || w.has_analogvalue()) break;
        if (io.type == BOOLEAN && w.digitalvalue() > 1) break;
        io_values_[i] = static_cast<double>(w.digitalvalue());
      }
      ok = true;
      break;
    }
    (ok ? counters_.io_writes : counters_.io_writes_rejected).fetch_add(1, std::memory_order_relaxed);
  }
}

void FriController::application(double now) {
  const double t = now - t_open_;
  const int level = req_safety_.exchange(-1);
  if (level >= SAFETY_STOP_LEVEL_0 && level <= SAFETY_STOP_LEVEL_2) {
    safety_ = static_cast<SafetyState>(level);
    counters_.safety.store(level, std::memory_order_relaxed);
    emit(FriEventType::SafetyStop, level);
    overlay_pending_ = false;
    if (state_ == COMMANDING_WAIT || state_ == COMMANDING_ACTIVE)
      end_overlay(true, FriAbortReason::SafetyStop, quality_ >= GOOD ? MONITORING_READY : MONITORING_WAIT);
    else
      hold_here();
  }
  if (req_release_.exchange(false) && safety_ != NORMAL_OPERATION) {
    safety_ = NORMAL_OPERATION;
    counters_.safety.store(NORMAL_OPERATION, std::memory_order_relaxed);
    emit(FriEventType::SafetyReleased);
  }
  bool start = req_start_.exchange(false);
  if (app_.overlay_after >= 0.0 && !overlay_after_done_ && t >= app_.overlay_after) {
    overlay_after_done_ = true;
    start = true;
  }
  if (start && !closing_) {
    if (safety_ != NORMAL_OPERATION) {
      emit(FriEventType::OverlayRefused);
    } else if (state_ != COMMANDING_WAIT && state_ != COMMANDING_ACTIVE && !overlay_pending_) {
      overlay_pending_ = true;
      emit(FriEventType::OverlayRequested, quality_ >= GOOD ? 0 : 1);
    }
  }
  if (req_stop_.exchange(false)) {
    overlay_pending_ = false;
    if (state_ == COMMANDING_WAIT || state_ == COMMANDING_ACTIVE)
      end_overlay(false, FriAbortReason::SessionClosed,
                  quality_ >= GOOD ? MONITORING_READY : MONITORING_WAIT);
  }
  if (state_ == COMMANDING_ACTIVE && app_.overlay_duration > 0.0 &&
      now - t_state_ >= app_.overlay_duration - 1e-9)
    end_overlay(false, FriAbortReason::SessionClosed,
                quality_ >= GOOD ? MONITORING_READY : MONITORING_WAIT);
}

void FriController::update_state(double now) {
  const bool good = quality_ >= GOOD;  // section 6: FAIR is not enough for commanding
  switch (state_) {
    case MONITORING_WAIT:
      if (good) set_state(MONITORING_READY);
      break;
    case MONITORING_READY:
      if (!good) {
        set_state(MONITORING_WAIT);
      } else if (overlay_pending_) {
        overlay_pending_ = false;
        echoes_ = 0;
        cw_first_sequence_ = sequence_ + 1;  // the next message is the first in CW
        set_state(COMMANDING_WAIT);
      }
      break;
    case COMMANDING_WAIT:
      if (!good) {
        end_overlay(true, FriAbortReason::Quality, MONITORING_WAIT);
      } else if (echoes_ >= options_.commanding_wait_answers) {
        tracking_ = 1.0;
        clamp_reported_ = false;
        torque_clamp_reported_ = false;
        counters_.overlays_started.fetch_add(1, std::memory_order_relaxed);
        set_state(COMMANDING_ACTIVE);
        emit(FriEventType::OverlayStarted);
        fresh_command_ = false;  // the echo itself is not a motion command
      } else if (now - t_state_ > options_.commanding_wait_timeout) {
        end_overlay(true, FriAbortReason::NoEcho, MONITORING_READY);
      }
      break;
    case COMMANDING_ACTIVE:
      if (!good) end_overlay(true, FriAbortReason::Quality, MONITORING_WAIT);
      break;
    case IDLE:
      break;
  }
}

void FriController::apply_mode_values() {
  if (options_.command_mode == TORQUE && fresh_has_torque_) {
    // The data-sheet joint torques bound what the client may add (the motor torque as a whole
    // is limited again by the test-bed).
    std::uint32_t mask = 0;  // model joints
    controller_to_model(robot_.model().arm, torque_wire_, tau_cmd_);
    for (int i = 0; i < kJoints; ++i) {
      const double t = tau_cmd_[i];
      tau_cmd_[i] = std::clamp(t, -torque_max_[i], torque_max_[i]);
      if (tau_cmd_[i] != t) mask |= 1u << i;
    }
    robot_.write_joint_torque(tau_cmd_);
    if (mask != 0) {
      counters_.torques_clamped.fetch_add(1, std::memory_order_relaxed);
      if (!torque_clamp_reported_) emit(FriEventType::TorqueClamped, static_cast<int>(mask));
      torque_clamp_reported_ = true;
    }
  } else if (options_.command_mode == WRENCH && fresh_has_wrench_) {
    // [Fx, Fy, Fz, tau_A, tau_B, tau_C] in the motion-centre frame (the flange here): A turns
    // about z, B about y, C about x (KUKA's Z-Y'-X'' angles), taken as moments about those axes.
    wrench_cmd_ << wrench_wire_[0], wrench_wire_[1], wrench_wire_[2], wrench_wire_[5], wrench_wire_[4], wrench_wire_[3];
    robot_.write_wrench(wrench_cmd_);
  }
}

void FriController::apply_command() {
  apply_mode_values();
  if (!fresh_has_position_) {
    // A header-only answer (the SDK template app sends one, section 5.1): nothing to move to.
    counters_.commands_without_position.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  // The robot's own limits, as a controller enforces them whatever the client sends: the joint
  // range (less the test-bed's soft margin) and one command period at the data-sheet speed
  // (and max_step) from the previous commanded position.
  std::uint32_t mask = 0;
  for (int i = 0; i < kJoints; ++i) {
    const double lo = std::max(q_min_[i], commanded_[i] - step_max_[i]);
    const double hi = std::min(q_max_[i], commanded_[i] + step_max_[i]);
    double q = command_in_[i];
    if (q < lo) {
      q = lo;
      mask |= 1u << i;
    } else if (q > hi) {
      q = hi;
      mask |= 1u << i;
    }
    target_[i] = q;
  }
  commanded_ = target_;
  robot_.write_position(commanded_, command_period());
  counters_.commands_applied.fetch_add(1, std::memory_order_relaxed);
  // trackingPerformance (section 4.6: 1 = commands executed at once): a moving average of
  // "this command was executed as sent" over about 10 commands.
  tracking_ = 0.9 * tracking_ + (mask == 0 ? 0.1 : 0.0);
  if (mask != 0) {
    counters_.commands_clamped.fetch_add(1, std::memory_order_relaxed);
    counters_.clamped_mask.fetch_or(mask, std::memory_order_relaxed);
    if (!clamp_reported_) emit(FriEventType::CommandClamped, static_cast<int>(mask));
    clamp_reported_ = true;
  }
}

void FriController::send_monitoring(double now, const timespec& stamp) {
  FRIMonitoringMessage& m = monitoring_;
  double w[kJoints];
  ++sequence_;
  MessageHeader* h = m.mutable_header();
  h->set_messageidentifier(kMonitoringMessageId);
  h->set_sequencecounter(sequence_);
  h->set_reflectedsequencecounter(reflected_);

  RobotInfo* ri = m.mutable_robotinfo();
  ri->set_numberofjoints(kJoints);
  ri->set_safetystate(safety_);
  // STOP 0 and STOP 1 end with the drives off (brakes hold); STOP 2 keeps them powered.
  const bool drives_off = safety_ == SAFETY_STOP_LEVEL_0 || safety_ == SAFETY_STOP_LEVEL_1;
  fill7(ri->mutable_drivestate(), drives_off ? OFF : ACTIVE);
  ri->set_operationmode(options_.operation_mode);
  ri->set_controlmode(options_.control_mode);

  robot_.read(state_sample_);
  MessageMonitorData* md = m.mutable_monitordata();
  to_wire(state_sample_.theta_measured, w);
  set_joint_values(*md->mutable_measuredjointposition(), w);
  to_wire(state_sample_.tau_measured, w);
  set_joint_values(*md->mutable_measuredtorque(), w);
  to_wire(commanded_, w);
  set_joint_values(*md->mutable_commandedjointposition(), w);  // always (section 4.5)
  to_wire(robot_.motor_torque(), w);
  set_joint_values(*md->mutable_commandedtorque(), w);
  // External torque: the controller's model of the arm along its motion minus the sensors.
  const VectorJ& ext = external_.update(state_sample_.t, robot_.theta_true(), robot_.dtheta_true(),
                                        state_sample_.tau_measured);
  to_wire(ext, w);
  set_joint_values(*md->mutable_externaltorque(), w);
  for (int i = 0; i < md->readiorequest_size(); ++i) {
    FriIOValue* v = md->mutable_readiorequest(i);
    // Section 6: BOOLEAN and DIGITAL carry digitalValue only, ANALOG analogValue only.
    if (v->type() == ANALOG)
      v->set_analogvalue(io_values_[static_cast<std::size_t>(i)]);
    else
      v->set_digitalvalue(static_cast<std::uint64_t>(io_values_[static_cast<std::size_t>(i)]));
  }
  TimeStamp* ts = md->mutable_timestamp();
  ts->set_sec(static_cast<std::uint32_t>(stamp.tv_sec));
  ts->set_nanosec(static_cast<std::uint32_t>(stamp.tv_nsec));

  ConnectionInfo* ci = m.mutable_connectioninfo();
  ci->set_sessionstate(state_);
  ci->set_quality(quality_);
  ci->set_sendperiod(static_cast<std::uint32_t>(options_.send_period_ms));
  ci->set_receivemultiplier(static_cast<std::uint32_t>(options_.receive_multiplier));

  MessageIpoData* ipo = m.mutable_ipodata();
  to_wire(ipo_, w);
  set_joint_values(*ipo->mutable_jointposition(), w);  // mandatory in CW and CA (section 7)
  ipo->set_clientcommandmode(options_.command_mode);
  ipo->set_overlaytype(JOINT);
  ipo->set_trackingperformance(state_ == COMMANDING_ACTIVE ? tracking_ : 0.0);

  CodecError err = CodecError::None;
  const std::size_t n = encode(m, std::span<std::uint8_t>(out_buf_, sizeof out_buf_), err);
  if (n == 0) {
    counters_.send_errors.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  counters_.sent.fetch_add(1, std::memory_order_relaxed);
  counters_.sequence.store(sequence_, std::memory_order_relaxed);
  counters_.state_mask.fetch_or(1u << state_, std::memory_order_relaxed);
  if (state_ != IDLE) quality_monitor_.sent(sequence_, now);  // IDLE is never answered
  double delay = 0.0;
  if (fault_out_.lose(delay)) {
    counters_.lost_to_client.fetch_add(1, std::memory_order_relaxed);
  } else if (delay > 0.0) {
    if (!out_line_.push(out_buf_, n, now, now + delay))
      counters_.delay_line_full.fetch_add(1, std::memory_order_relaxed);
  } else if (!socket_.send_to(out_buf_, n, client_)) {
    counters_.send_errors.fetch_add(1, std::memory_order_relaxed);
  }
}

void FriController::flush_outbound(double now) {
  while (const Datagram* d = out_line_.pop_due(now))
    if (!socket_.send_to(d->bytes.data(), d->size, client_))
      counters_.send_errors.fetch_add(1, std::memory_order_relaxed);
}

void FriController::cycle(double now, const timespec& stamp, double sim_dt) {
  now_ = now;
  if (state_ == IDLE && !closing_) open_session(now);
  fresh_command_ = false;
  receive(now);
  application(now);
  const FRIConnectionQuality q = quality_monitor_.evaluate(now);
  if (q != quality_) emit(FriEventType::QualityChanged, quality_, q);
  quality_ = q;
  counters_.quality.store(q, std::memory_order_relaxed);
  counters_.on_time_fraction.store(quality_monitor_.on_time_fraction(), std::memory_order_relaxed);
  counters_.mean_latency.store(quality_monitor_.mean_latency(), std::memory_order_relaxed);
  if (!closing_) {
    update_state(now);
    diagnose(now);
  }
  if (fresh_command_ && mode_problem_ != FriModeProblem::None &&
      (state_ == COMMANDING_WAIT || state_ == COMMANDING_ACTIVE)) {
    // Refused, as the real controller's consistency check does: the overlay errs.
    counters_.mode_refused.fetch_add(1, std::memory_order_relaxed);
    end_overlay(true, FriAbortReason::CommandMode, quality_ >= GOOD ? MONITORING_READY : MONITORING_WAIT);
    fresh_command_ = false;
  }
  if (fresh_command_) {
    if (state_ == COMMANDING_ACTIVE && safety_ == NORMAL_OPERATION)
      apply_command();
    else
      counters_.commands_ignored.fetch_add(1, std::memory_order_relaxed);  // section 7: only CA moves
  }
  if (closing_) ++idle_sent_;
  send_monitoring(now, stamp);
  if (sim_dt > 0.0) robot_.advance(sim_dt);
}

// Why the quality stays below GOOD (see the header): once after diagnosis_after, then every
// diagnosis_interval, or at once when a new reason turns up. Allocation-free; the loopback probe
// (a bind of the client's port) costs three system calls per line.
void FriController::diagnose(double now) {
  if (quality_ >= GOOD) {
    trouble_since_ = -1.0;
    diagnosed_at_ = -1.0;
    diagnosed_mask_ = 0;
    foreign_interval_ = foreign_valid_interval_ = 0;
    unreachable_seen_ = socket_.unreachable();
    return;
  }
  if (trouble_since_ < 0.0) trouble_since_ = now;
  if (now - trouble_since_ < options_.diagnosis_after) return;
  socket_.drain_errors();
  counters_.unreachable.store(socket_.unreachable(), std::memory_order_relaxed);
  const double silent = now - (last_client_datagram_ < 0.0 ? t_open_ : last_client_datagram_);
  const std::uint64_t unreachable = socket_.unreachable() - unreachable_seen_;
  std::uint32_t mask = 0;
  const auto bit = [](FriDiagnosis d) { return 1u << static_cast<unsigned>(d); };
  if (silent >= options_.diagnosis_after) mask |= bit(FriDiagnosis::NoDatagram);
  if (foreign_interval_ > 0) mask |= bit(FriDiagnosis::Foreign);
  if (unreachable > 0) mask |= bit(FriDiagnosis::Unreachable);
  const bool answering = silent < options_.diagnosis_after && counters_.answers.load(std::memory_order_relaxed) > 0;
  if (answering)
    mask |= quality_monitor_.mean_latency() > quality_monitor_.deadline() ? bit(FriDiagnosis::Late) : bit(FriDiagnosis::Lossy);
  const bool due = diagnosed_at_ < 0.0 || now - diagnosed_at_ >= options_.diagnosis_interval ||
                   (mask & ~diagnosed_mask_) != 0;
  if (mask == 0 || !due) return;
  const double window = quality_monitor_.window_messages() * period_;
  for (unsigned k = 0; k <= static_cast<unsigned>(FriDiagnosis::Lossy); ++k) {
    if (!(mask & (1u << k))) continue;
    FriEvent e;
    e.type = FriEventType::Diagnosis;
    e.a = static_cast<int>(k);
    e.addr = client_;
    e.local.sin_family = AF_INET;
    e.local.sin_port = htons(static_cast<std::uint16_t>(socket_.port()));
    switch (static_cast<FriDiagnosis>(k)) {
      case FriDiagnosis::NoDatagram:
        e.x = last_client_datagram_ < 0.0 ? -1.0 : last_client_datagram_ - t_open_;
        e.y = silent;
        e.b = static_cast<int>(std::min<std::uint64_t>(counters_.answers.load(std::memory_order_relaxed), 1u << 30));
        break;
      case FriDiagnosis::Foreign:
        e.local = foreign_from_;
        e.b = static_cast<int>(std::min<std::uint64_t>(foreign_interval_, 1u << 30));
        e.c = foreign_valid_interval_ > 0 ? 1 : 0;
        break;
      case FriDiagnosis::Unreachable: {
        e.b = static_cast<int>(std::min<std::uint64_t>(unreachable, 1u << 30));
        // On this host: is the client's port bound at all? (A client that filters on the
        // controller's address holds it and still refuses our datagrams.)
        if (is_loopback(client_) && socket_.port() != ntohs(client_.sin_port)) {
          const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
          if (fd >= 0) {
            sockaddr_in a{};
            a.sin_family = AF_INET;
            a.sin_addr.s_addr = htonl(INADDR_ANY);
            a.sin_port = client_.sin_port;
            if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) e.c = 1;
            else if (errno == EADDRINUSE) e.c = 2;
            ::close(fd);
          }
        }
        break;
      }
      case FriDiagnosis::Late:
        e.x = quality_monitor_.mean_latency() - quality_monitor_.deadline();
        e.y = quality_monitor_.deadline();
        e.z = window;
        e.b = static_cast<int>(std::lround(100.0 * quality_monitor_.on_time_fraction()));
        break;
      case FriDiagnosis::Lossy:
        e.z = window;
        e.b = static_cast<int>(std::lround(100.0 * quality_monitor_.on_time_fraction()));
        break;
    }
    push_event(e);
    counters_.diagnoses.fetch_add(1, std::memory_order_relaxed);
  }
  diagnosed_at_ = now;
  diagnosed_mask_ = mask;
  foreign_interval_ = foreign_valid_interval_ = 0;
  unreachable_seen_ = socket_.unreachable();
}

// ---- Real-time loop.

FriRunSummary run_fri_controller(FriController& c, const FriRunOptions& o, const std::atomic<bool>& stop) {
  FriRunSummary s;
  const double period = c.send_period();
  int old_policy = sched_getscheduler(0);
  sched_param old_param{};
  sched_getparam(0, &old_param);
  if (o.realtime_priority) {
    const RealtimeScheduling rt = request_realtime_scheduling();
    s.realtime_scheduling = rt.obtained();
    if (!rt.fifo) s.scheduling_note = std::string("SCHED_FIFO refused (") + std::strerror(rt.fifo_errno) + ")";
    if (!rt.locked) s.scheduling_note += std::string(s.scheduling_note.empty() ? "" : "; ") + "mlockall refused";
  }
  if (o.bare_loop_cycles > 0) {
    LogHistogram bare;
    measure_sleep_lateness(period, o.bare_loop_cycles, bare);
    s.bare_p50 = bare.percentile(0.5);
    s.bare_p99 = bare.percentile(0.99);
    s.bare_max = bare.max();
  }

  LogHistogram lateness, work;
  const double t0 = monotonic_seconds();
  timespec realtime0;
  clock_gettime(CLOCK_REALTIME, &realtime0);
  c.open_session(t0);
  double next = t0;       // deadline of the current cycle
  double sim_wall = t0;   // the wall time the robot's state stands for
  double first_start = t0, last_start = t0;
  for (;;) {
    const double now = monotonic_seconds();
    if (s.cycles == 0) first_start = now;
    last_start = now;
    // The sample's time, not the send time: the state stands for sim_wall (the test-bed's
    // physics runs on the period grid and catches up after a stall), as a real controller stamps
    // its samples on its own cycle. A client that differentiates positions needs this.
    timespec stamp = realtime0;
    {
      const auto ns = static_cast<long long>(std::llround((sim_wall - t0) * 1e9)) + stamp.tv_nsec;
      stamp.tv_sec += static_cast<time_t>(ns / 1000000000LL);
      stamp.tv_nsec = static_cast<long>(ns % 1000000000LL);
    }
    double following = next + period;
    const double sim_dt = std::clamp(following - sim_wall, 0.0, 10.0 * period + 0.1);
    c.cycle(now, stamp, sim_dt);
    work.add(monotonic_seconds() - now);
    sim_wall += sim_dt;
    ++s.cycles;
    if (c.finished()) break;
    if (!c.closing() && (stop.load(std::memory_order_relaxed) || (o.duration > 0.0 && now - t0 >= o.duration)))
      c.close_session();
    // Sleep to the next deadline, waking for delayed outbound datagrams on their due time.
    for (;;) {
      const double due = std::min(following, c.next_outbound_due());
      sleep_until_monotonic(due);
      const double t = monotonic_seconds();
      c.flush_outbound(t);
      if (t >= following) break;
    }
    const double late = monotonic_seconds() - following;
    lateness.add(late);
    if (late > period) ++s.deadline_misses;
    // A short stall is caught up (the next cycles follow at once), so that the mean period is
    // the announced sendPeriod; after a long one the schedule is re-anchored instead of sending
    // a burst.
    if (late > kReanchorPeriods * period) following = monotonic_seconds();
    next = following;
  }
  // Delayed datagrams still on their way (the IDLE announcements among them).
  const double give_up = monotonic_seconds() + 1.0;
  while (std::isfinite(c.next_outbound_due()) && monotonic_seconds() < give_up) {
    sleep_until_monotonic(std::min(c.next_outbound_due(), give_up));
    c.flush_outbound(monotonic_seconds());
  }
  s.wall_time = monotonic_seconds() - t0;
  s.lateness_p50 = lateness.percentile(0.5);
  s.lateness_p99 = lateness.percentile(0.99);
  s.lateness_max = lateness.max();
  s.cycle_p50 = work.percentile(0.5);
  s.cycle_p99 = work.percentile(0.99);
  s.cycle_max = work.max();
  s.period_mean = s.cycles > 1 ? (last_start - first_start) / static_cast<double>(s.cycles - 1) : 0.0;
  if (o.realtime_priority) {
    munlockall();
    sched_setscheduler(0, old_policy, &old_param);
  }
  return s;
}

}  // namespace spacehil::fri
