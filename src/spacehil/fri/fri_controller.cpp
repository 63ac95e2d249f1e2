#include "spacehil/fri/fri_controller.hpp"

#include "spacehil/util/clock.hpp"
#include "spacehil/util/realtime.hpp"

#include <sched.h>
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
}

const char* to_string(FriAbortReason r) {
  switch (r) {
    case FriAbortReason::Quality: return "connection quality fell below GOOD";
    case FriAbortReason::SafetyStop: return "safety stop";
    case FriAbortReason::NoEcho: return "the client did not echo the IPO setpoint in COMMANDING_WAIT";
    case FriAbortReason::SessionClosed: return "session closed";
  }
  return "?";
}

std::string describe(const FriEvent& e) {
  char buf[200];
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
      std::snprintf(buf, sizeof buf, "overlay ABORTED: %s; holding position (start it again with 'start')",
                    to_string(static_cast<FriAbortReason>(e.a)));
      break;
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
  char out[260];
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
      events_(kEventCapacity) {
  const Arm& arm = robot.model().arm;
  if (arm.n != kJoints)
    throw std::invalid_argument("FRI controller: the arm has " + std::to_string(arm.n) +
                                " joints; FRI's LBR messages carry exactly 7 (facts sheet section 2)");
  const double t_cmd = command_period();
  sign_.resize(kJoints);
  q_min_.resize(kJoints);
  q_max_.resize(kJoints);
  step_max_.resize(kJoints);
  for (int i = 0; i < kJoints; ++i) {
    const JointLimits& L = arm.links[i].limits;
    sign_[i] = arm.controller_joint_sign[i];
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
  robot_.read(state_sample_);
}

void FriController::emit(FriEventType type, int a, int b) {
  FriEvent e;
  e.type = type;
  e.a = a;
  e.b = b;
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
  for (int i = 0; i < kJoints; ++i) wire[i] = sign_[i] * model[i];
}

void FriController::hold_here() {
  // Freeze the servo's setpoint where it is now (the robot stops; no jump to a target ahead).
  commanded_ = robot_.theta_cmd();
  robot_.write_position(commanded_, period_);
  ipo_ = commanded_;
}

void FriController::end_overlay(bool aborted, FriAbortReason reason, FRISessionState next) {
  if (aborted) {
    hold_here();
    counters_.overlays_aborted.fetch_add(1, std::memory_order_relaxed);
    emit(FriEventType::OverlayAborted, static_cast<int>(reason));
    if (app_.retry_after_abort && (reason == FriAbortReason::Quality || reason == FriAbortReason::NoEcho)) {
      overlay_pending_ = true;
      emit(FriEventType::OverlayRequested, 2);
    }
  } else {
    // The robot finishes the last commanded step and holds there: the new IPO setpoint.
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
      continue;
    }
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
  if (err != CodecError::None) {
    counters_.invalid.fetch_add(1, std::memory_order_relaxed);
    if (!invalid_reported_) emit(FriEventType::InvalidDatagram, static_cast<int>(err));
    invalid_reported_ = true;
    return;
  }
  counters_.answers.fetch_add(1, std::memory_order_relaxed);
  const MessageHeader& h = command_.header();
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
  if (!fresh_has_position_) return;
  for (int i = 0; i < kJoints; ++i) command_in_[i] = sign_[i] * command_wire_[i];
  // COMMANDING_WAIT: an answer to one of the CW messages that echoes the IPO setpoint.
  if (state_ == COMMANDING_WAIT &&
      static_cast<std::uint32_t>(h.reflectedsequencecounter() - cw_first_sequence_) < 0x80000000u &&
      (command_in_ - ipo_).cwiseAbs().maxCoeff() <= options_.echo_tolerance)
    ++echoes_;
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

void FriController::apply_command() {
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
  ri->set_controlmode(POSITION_CONTROLMODE);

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
  // External torque = measured minus what the robot's own dynamics explain. The test-bed has no
  // contacts and the controller's model is exact, so this is the torque sensors' noise.
  for (int i = 0; i < kJoints; ++i)
    w[i] = sign_[i] * (state_sample_.tau_measured[i] - robot_.tau_transmitted()[i]);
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
  ipo->set_clientcommandmode(POSITION);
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
  if (!closing_) update_state(now);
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
