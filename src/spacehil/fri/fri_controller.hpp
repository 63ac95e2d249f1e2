#pragma once
// The virtual test-bed as a KUKA Sunrise robot controller speaking FRI 1.15 (the controller side
// of shared/reference/kuka_fri_protocol.md, "the sheet" below), with a robot application of its
// own: it holds position and starts a joint-position overlay on request.
//
// Per send period (FriController::cycle):
//   1. drain the socket: datagrams from anyone but <client host>:<client port> are counted and
//      dropped (foreign); the others go through the injected link faults (fri_link.hpp);
//   2. decode the due ones (invalid ones counted and dropped; the codec checks identifier
//      0x34001 and 7 values per vector, section 3 and 2); each valid one is an answer to the
//      monitoring message it reflects (quality, fri_quality.hpp); the newest by the client's
//      sequence counter is the command of this cycle; header.reflectedSequenceCounter of our
//      next messages is its sequence counter (section 8);
//   3. robot application: overlay start/stop requests and timers, safety stop and release;
//   4. quality over the sliding window; session state machine (below);
//   5. COMMANDING_ACTIVE only: the command's joint positions (KUKA's signs and axis order, mapped
//      to the model's by Arm::controller_joint_sign and _order) become the servo's target
//      (MuJoCo's joints are in model order), limited as a robot
//      controller does (joint range less MujocoTestbed::kSoftLimitMargin, data-sheet joint speed
//      x command period, optional max step); in every other state commands are ignored;
//   6. one monitoring message, all fields of section 4 with exactly 7 values per vector, our
//      sequence counter +1, sent through the link faults;
//   7. the MuJoCo robot advances to the next period.
//
// Session states (section 7 [DOC] progression; the first message is never IDLE):
//   open                -> MONITORING_WAIT
//   MONITORING_WAIT     -> MONITORING_READY  quality >= GOOD
//   MONITORING_READY    -> MONITORING_WAIT   quality < GOOD
//   MONITORING_READY    -> COMMANDING_WAIT   the application starts a motion with an overlay
//                                            (a start request waits here while quality < GOOD,
//                                            as FRISession.await() would)
//   COMMANDING_WAIT     -> COMMANDING_ACTIVE commanding_wait_answers answers received in
//                                            COMMANDING_WAIT whose jointPosition echoes the IPO
//                                            setpoint (what the SDK's LBRClient sends, section 7)
//   COMMANDING_*        -> MONITORING_*      the overlay ends (duration, stop request): the robot
//                                            holds the last commanded position, which becomes the
//                                            IPO setpoint; or it is ABORTED (quality < GOOD,
//                                            safety stop, no echo within commanding_wait_timeout):
//                                            the setpoint freezes where it is, reported as an
//                                            event (section 9: the robot application errs)
//   any                 -> IDLE              close_session(): announced for idle_announcements
//                                            periods (clients exit on IDLE, section 10).
// Client command modes (sections 4.6, 5.2, 7): FriControllerOptions::command_mode is announced
// in ipoData.clientCommandMode and control_mode in robotInfo.controlMode, as a Sunrise
// application selects them (the FRI overlay's ClientCommandMode, the motion's control mode);
// the MuJoCo robot follows the matching law (mujoco/testbed.hpp: position servo, joint or
// Cartesian impedance). TORQUE needs joint impedance control, WRENCH Cartesian impedance
// (validate() refuses anything else, and TORQUE with a command period over 5 ms, section 9).
// In COMMANDING_WAIT and _ACTIVE every answer must carry the fields of the mode and no other:
// POSITION jointPosition only, TORQUE jointPosition + jointTorque, WRENCH jointPosition +
// cartesianWrenchFeedForward (section 7); an answer that does not is refused: the overlay is
// ABORTED, naming the missing or unexpected field (FriAbortReason::CommandMode). In CA the
// commanded torques are limited to the data-sheet joint torques (JointLimits::torque_max),
// counted and the first clamp of an overlay reported; the wrench is applied as sent (the
// motor torques are limited by the test-bed).
// Transformations (sections 4.1, 4.7, 5.2): the names in FriControllerOptions::transformations
// are requested in every monitoring message (requestedTransformations, names only as the
// client reads only them); the client's commandedTransformations of those names (12 values,
// 3x4 row-major, translation in mm as KUKA's frames) are queued with their time stamps for a
// log (next_transformation()); others are rejected and counted.
// Diagnosis (when quality stays below GOOD for diagnosis_after): events of type Diagnosis
// say why, once and then every diagnosis_interval while it lasts: no datagram from the client
// since ..., datagrams from another address than the configured one, ICMP port unreachable for
// our datagrams (with a loopback probe of the client's port: nothing bound there, or a client
// that filters on the controller's address), answers that arrive late (by how much, against
// the deadline) or too few.
// External torque (section 4.5 externalTorque): the controller's model of the arm (MuJoCo's
// inverse dynamics of the test-bed's arm along the true motion) minus the torque sensors, the
// torque the environment applies to the joints (fri_external_torque.hpp).
// IOs (sections 4.5, 5.2, 6): FriControllerOptions::ios are listed with their values in every
// message; valid writeIORequest entries for OUTPUT IOs change them (any non-IDLE state).
// docs/fri_testbed.md has the whole picture (quality thresholds, ports, faults, figures).
#include <atomic>
#include <cstdint>
#include <ctime>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "spacehil/fri/fri_codec.hpp"
#include "spacehil/fri/fri_external_torque.hpp"
#include "spacehil/util/spsc_queue.hpp"
#include "spacehil/fri/fri_link.hpp"
#include "spacehil/fri/fri_quality.hpp"
#include "spacehil/mujoco/testbed.hpp"

#include <netinet/in.h>

namespace spacehil::fri {

// An IO configured for FRI (section 4.5 readIORequest, 5.2 writeIORequest, 6 IO rules). The
// controller lists every IO with its current value in each monitoring message; a client may
// write OUTPUT IOs.
struct FriIo {
  std::string name;  // "Group.IO", at most 63 characters
  FriIOType type = BOOLEAN;
  FriIODirection direction = INPUT;
  double value = 0.0;  // BOOLEAN 0/1, DIGITAL a non-negative integer, ANALOG any
};
// The IOs of KUKA's IOAccess example (its client reads FRI.In_Bool_Clock_Enabled and writes
// FRI.Out_Analog_Deci_Seconds and FRI.Out_Integer_Seconds; it throws when they are not listed).
std::vector<FriIo> example_ios();

struct FriControllerOptions {
  int client_port = kDefaultPort;            // where the client listens (section 1: 30200)
  std::string client_host = "127.0.0.1";
  // The controller's own UDP port: -1 = the client's port (section 1; a client given a host
  // accepts only datagrams from <host>:<its port>), or client_port + 1 for a loopback client
  // (which holds client_port itself); 0 = any free port.
  int local_port = -1;
  int send_period_ms = 1;      // 1..100 (section 9)
  int receive_multiplier = 1;  // >= 1 (section 8)
  OperationMode operation_mode = AUTOMATIC_MODE;
  QualityThresholds quality;
  // Limits on the commanded positions, besides the joint ranges and speeds of the arm.
  double max_step = std::numeric_limits<double>::infinity();  // rad per command, every joint
  int commanding_wait_answers = 3;      // IPO echoes needed to go from CW to CA
  double commanding_wait_timeout = 2.0;  // s in CW without them: abort
  double echo_tolerance = 1e-6;          // rad, |echo - IPO setpoint| of a CW answer
  int idle_announcements = 5;            // IDLE messages sent when the session closes
  LinkFaults faults;
  std::vector<FriIo> ios;                // at most 10 (section 4.5)
  // Client command mode and the motion's control mode (see above), and the impedance
  // parameters of the control mode.
  ClientCommandMode command_mode = POSITION;
  ControlMode control_mode = POSITION_CONTROLMODE;
  ImpedanceSettings impedance;
  // Frames the client must provide (a transformation provider), at most 5, 1..63 characters.
  std::vector<std::string> transformations;
  // Diagnosis: quality below GOOD this long before the first line, then a line per interval.
  double diagnosis_after = 0.5;     // s
  double diagnosis_interval = 5.0;  // s
};

// The control mode a client command mode needs on Sunrise (TORQUE: joint impedance, WRENCH:
// Cartesian impedance, POSITION: position control).
ControlMode default_control_mode(ClientCommandMode mode);

// Throws std::invalid_argument naming the option.
void validate(const FriControllerOptions& options);

// The robot application (a Sunrise Java application would do this with FRISession and
// positionHold(...).addMotionOverlay(overlay)).
struct RobotApplicationOptions {
  double overlay_after = -1.0;     // s after the session opened: start an overlay (< 0: never)
  double overlay_duration = -1.0;  // s the overlay runs in COMMANDING_ACTIVE (<= 0: until stopped)
  // After an abort for quality or a missing echo (not a safety stop), request the overlay again
  // (a robot application that catches the motion's error and retries); default: it stays aborted.
  bool retry_after_abort = false;
};

enum class FriEventType : std::uint8_t {
  StateChanged,      // a = old state, b = new state
  QualityChanged,    // a = old quality, b = new quality
  OverlayRequested,  // start request accepted (a = 1: waiting for quality GOOD, 2: retry)
  OverlayStarted,    // entered COMMANDING_ACTIVE
  OverlayEnded,      // ended normally (duration or stop request)
  OverlayAborted,    // a = FriAbortReason
  OverlayRefused,    // a start request while a safety stop is active
  SafetyStop,        // a = SafetyState
  SafetyReleased,
  CommandClamped,    // first clamped command of an overlay (a = mask of model joints)
  ForeignDatagram,   // first one from an address (counted always, reported once per session)
  InvalidDatagram,   // first one (a = CodecError)
  // Added for the command modes, transformations and the diagnosis:
  TorqueClamped,           // first commanded torque over the limits of an overlay (a = mask of model joints)
  TransformationReceived,  // first one of a name (text = name, x/y/z = translation [mm])
  TransformationRejected,  // first rejected one (text = name, a = FriTransformationProblem)
  Diagnosis,               // a = FriDiagnosis, other fields per kind (describe())
};

enum class FriAbortReason : std::uint8_t { Quality, SafetyStop, NoEcho, SessionClosed, CommandMode };

// What is wrong with a command for the announced client command mode (CW and CA, section 7).
enum class FriModeProblem : std::uint8_t { None, MissingTorque, MissingWrench, UnexpectedTorque, UnexpectedWrench };
enum class FriTransformationProblem : std::uint8_t { NotRequested, BadMatrix };
// The diagnosis lines (FriEventType::Diagnosis, a = kind).
enum class FriDiagnosis : std::uint8_t {
  NoDatagram,   // x = session time of the last datagram from the client (< 0: none), y = s ago, b = answers so far
  Foreign,      // addr = the foreign sender, b = datagrams in the interval, c = 1 if valid FRI commands
  Unreachable,  // b = ICMP errors in the interval, c = loopback probe: 0 no probe, 1 port free, 2 port held
  Late,         // x = mean latency beyond the deadline [s], y = deadline [s], z = quality window [s], b = % on time
  Lossy,        // b = % of the expected answers on time, z = quality window [s]
};
const char* to_string(FriAbortReason reason);

struct FriEvent {
  FriEventType type = FriEventType::StateChanged;
  int a = 0, b = 0, c = 0;
  double x = 0.0, y = 0.0, z = 0.0;
  sockaddr_in addr{};     // configured client (Diagnosis) or the sender it concerns
  sockaddr_in local{};    // our own address (port) for Diagnosis
  char text[kMaxNameChars + 1] = {};  // a transformation's name
  std::uint32_t sequence = 0;  // our sequence counter when it happened
  double t = 0.0;              // s since the session opened
};
std::string describe(const FriEvent& event);

// A transformation the client returned (section 5.2), for the log.
struct FriTransformationRecord {
  double t = 0.0;                 // s since the session opened, at the answer's arrival
  std::uint32_t reflected = 0;    // the monitoring message it answers
  std::uint32_t client_sequence = 0;
  int index = 0;                  // into FriControllerOptions::transformations
  double matrix[kMaxMatrixElements] = {};  // 3x4 row-major, as on the wire (translation in mm)
  bool has_timestamp = false;
  std::uint32_t sec = 0, nanosec = 0;
};

// Counters, written by the cycle (relaxed atomics, so a status thread may read them).
struct FriCounters {
  std::atomic<std::uint64_t> sent{0}, send_errors{0}, lost_to_client{0};
  std::atomic<std::uint64_t> received{0}, answers{0}, on_time{0}, lost_from_client{0};
  std::atomic<std::uint64_t> foreign{0}, invalid{0}, stale{0}, delay_line_full{0};
  std::atomic<std::uint64_t> commands_applied{0}, commands_ignored{0}, commands_clamped{0};
  std::atomic<std::uint64_t> commands_without_position{0};
  std::atomic<std::uint64_t> overlays_started{0}, overlays_ended{0}, overlays_aborted{0};
  std::atomic<std::uint64_t> io_writes{0}, io_writes_rejected{0};
  std::atomic<std::uint64_t> torques_clamped{0}, mode_refused{0};
  std::atomic<std::uint64_t> transformations{0}, transformations_rejected{0}, transformations_unlogged{0};
  std::atomic<std::uint64_t> unreachable{0}, diagnoses{0};
  std::atomic<std::uint32_t> state_mask{0};  // bit s: state s was announced
  std::atomic<std::uint32_t> clamped_mask{0};  // model joints ever clamped
  std::atomic<int> state{IDLE}, quality{POOR}, safety{NORMAL_OPERATION};
  std::atomic<std::uint32_t> sequence{0};
  std::atomic<double> on_time_fraction{0.0}, mean_latency{0.0};
};

class FriController {
 public:
  // The robot must be a 7-joint arm (section 2: every vector has exactly 7 values). Throws
  // std::invalid_argument for bad options, std::runtime_error when the socket cannot be had.
  FriController(MujocoTestbed& robot, const FriControllerOptions& options,
                const RobotApplicationOptions& application = {});

  // Starts the session (MONITORING_WAIT). `now`: CLOCK_MONOTONIC seconds.
  void open_session(double now);
  // One send period (see above): `now` CLOCK_MONOTONIC [s], `stamp` the controller's clock for
  // monitorData.timestamp, then the robot advances by sim_dt [s].
  void cycle(double now, const timespec& stamp, double sim_dt);
  // Ends the overlay (if any) and switches to IDLE; the next idle_announcements cycles send IDLE.
  void close_session();
  bool closing() const { return closing_; }
  // True once the IDLE announcements have gone out (after close_session()).
  bool finished() const { return closing_ && idle_sent_ >= options_.idle_announcements; }
  // Outbound datagrams held back by injected delay: send those due by `now`.
  void flush_outbound(double now);
  double next_outbound_due() const { return out_line_.next_due(); }

  // ---- Robot application requests: thread-safe, taken at the next cycle.
  void request_overlay_start() { req_start_.store(true); }
  void request_overlay_stop() { req_stop_.store(true); }
  void request_safety_stop(SafetyState level) { req_safety_.store(static_cast<int>(level)); }
  void request_safety_release() { req_release_.store(true); }

  // ---- State (loop thread, or the atomics in counters() from another thread).
  FRISessionState state() const { return state_; }
  FRIConnectionQuality quality() const { return quality_; }
  SafetyState safety_state() const { return safety_; }
  std::uint32_t sequence() const { return sequence_; }
  const FriCounters& counters() const { return counters_; }
  const QualityMonitor& quality_monitor() const { return quality_monitor_; }
  const LogHistogram& latency_histogram() const { return latency_; }
  int local_port() const { return socket_.port(); }
  const sockaddr_in& client_address() const { return client_; }
  double send_period() const { return period_; }
  double command_period() const { return period_ * options_.receive_multiplier; }
  // Events since the last call (consumer: one thread).
  bool next_event(FriEvent& event) { return events_.try_pop(event); }
  // Transformations returned by the client since the last call (consumer: one thread).
  bool next_transformation(FriTransformationRecord& r) { return transformation_log_.try_pop(r); }
  // Per requested name: how many were received, the latest.
  std::uint64_t transformation_count(std::size_t i) const { return transformation_count_[i]; }
  const FriTransformationRecord& latest_transformation(std::size_t i) const { return latest_[i]; }
  // Model-convention setpoints: the IPO (hold) position and the last commanded target.
  const VectorJ& ipo_position() const { return ipo_; }
  const VectorJ& commanded_position() const { return commanded_; }
  const MujocoTestbed& robot() const { return robot_; }
  double io_value(std::size_t i) const { return io_values_[i]; }
  const FriControllerOptions& options() const { return options_; }

 private:
  void receive(double now);
  void handle_datagram(const std::uint8_t* data, std::size_t size, double arrival);
  void application(double now);
  void update_state(double now);
  void apply_command();
  void send_monitoring(double now, const timespec& stamp);
  void set_state(FRISessionState s);
  void end_overlay(bool aborted, FriAbortReason reason, FRISessionState next);
  void hold_here();
  void emit(FriEventType type, int a = 0, int b = 0, int c = 0);
  void push_event(const FriEvent& e);
  void to_wire(const VectorJ& model, double* wire) const;
  void write_ios();
  void take_transformations(double arrival);
  void apply_mode_values();
  void diagnose(double now);
  void zero_mode_values();

  MujocoTestbed& robot_;
  FriControllerOptions options_;
  RobotApplicationOptions app_;
  double period_ = 0.001;
  sockaddr_in client_{};
  UdpSocket socket_;
  FaultDraw fault_out_, fault_in_;
  DelayLine out_line_, in_line_;
  QualityMonitor quality_monitor_;
  LogHistogram latency_;
  SpscQueue<FriEvent> events_;
  SpscQueue<FriTransformationRecord> transformation_log_;
  FriCounters counters_;

  // Session.
  FRISessionState state_ = IDLE;
  FRIConnectionQuality quality_ = POOR;
  SafetyState safety_ = NORMAL_OPERATION;
  std::uint32_t sequence_ = 0;    // of our newest monitoring message
  std::uint32_t reflected_ = 0;   // the client's newest sequence counter
  bool have_command_ = false;     // a command was ever received
  bool fresh_command_ = false;    // a newer command arrived this cycle
  bool fresh_has_position_ = false;
  double t_open_ = 0.0, now_ = 0.0;
  bool closing_ = false;
  int idle_sent_ = 0;
  bool foreign_reported_ = false, invalid_reported_ = false;

  // Command modes.
  bool fresh_has_torque_ = false, fresh_has_wrench_ = false;
  FriModeProblem mode_problem_ = FriModeProblem::None;  // of the newest command
  bool torque_clamp_reported_ = false;
  double torque_wire_[kJoints] = {};
  double wrench_wire_[kMaxCartesianElements] = {};
  VectorJ torque_max_, tau_cmd_, zero_j_;
  Vector6d wrench_cmd_ = Vector6d::Zero();

  // Transformations.
  std::vector<std::uint64_t> transformation_count_;
  std::vector<FriTransformationRecord> latest_;
  bool transformation_rejected_reported_ = false;

  // Diagnosis.
  double last_client_datagram_ = -1.0;  // monotonic s, any datagram from the client
  std::uint64_t foreign_interval_ = 0, foreign_valid_interval_ = 0;
  sockaddr_in foreign_from_{};
  std::uint64_t unreachable_seen_ = 0;   // socket_.unreachable() at the last diagnosis
  double trouble_since_ = -1.0, diagnosed_at_ = -1.0;
  std::uint32_t diagnosed_mask_ = 0;
  FRICommandMessage foreign_command_;

  // Robot application.
  std::atomic<bool> req_start_{false}, req_stop_{false}, req_release_{false};
  std::atomic<int> req_safety_{-1};
  bool overlay_pending_ = false, overlay_pending_reported_ = false;
  bool overlay_after_done_ = false;
  double t_state_ = 0.0;         // when the current state was entered
  int echoes_ = 0;               // CW: answers echoing the IPO setpoint
  std::uint32_t cw_first_sequence_ = 0;  // our first message in COMMANDING_WAIT
  bool clamp_reported_ = false;
  double tracking_ = 0.0;        // ipoData.trackingPerformance

  // Joint data, model convention.
  VectorJ q_min_, q_max_, step_max_;
  VectorJ ipo_, commanded_, command_in_, target_;
  double command_wire_[kJoints] = {};
  RobotState state_sample_;
  ExternalTorqueEstimator external_;  // monitorData.externalTorque (fri_external_torque.hpp)
  std::vector<double> io_values_;  // current value of options_.ios[i]

  // Messages, reused (protobuf keeps their storage: no allocation once warmed up).
  FRIMonitoringMessage monitoring_;
  FRICommandMessage command_;
  std::uint8_t out_buf_[kMaxDatagramBytes] = {};
  std::uint8_t in_buf_[kMaxDatagramBytes + 1] = {};
};

// ---- The real-time loop of `spacehil testbed`.

struct FriRunOptions {
  double duration = 0.0;        // s; <= 0: until stop
  bool realtime_priority = true;  // try SCHED_FIFO (priority 80) and mlockall
  int bare_loop_cycles = 0;     // a bare clock_nanosleep loop at the send period first (reference)
};

struct FriRunSummary {
  double wall_time = 0.0;
  std::uint64_t cycles = 0, deadline_misses = 0;
  bool realtime_scheduling = false;
  std::string scheduling_note;
  double lateness_p50 = 0.0, lateness_p99 = 0.0, lateness_max = 0.0;  // s
  double bare_p50 = 0.0, bare_p99 = 0.0, bare_max = 0.0;              // s
  double period_mean = 0.0;  // s, mean interval between cycle starts
  double cycle_p50 = 0.0, cycle_p99 = 0.0, cycle_max = 0.0;  // s, work of one cycle (incl. MuJoCo)
};

// Opens the session, runs a cycle every send period on absolute CLOCK_MONOTONIC deadlines
// (clock_nanosleep TIMER_ABSTIME; between cycles it wakes for delayed outbound datagrams) until
// `stop` is set or the duration is over, then closes the session (IDLE announced) and returns.
// A cycle that starts more than one period late counts as a deadline miss; up to 5 periods late
// the schedule is kept (the following cycles run at once: the mean period stays the announced
// one), later it is re-anchored (no burst), and the robot is advanced by the time that passed.
FriRunSummary run_fri_controller(FriController& controller, const FriRunOptions& options,
                                 const std::atomic<bool>& stop);

}  // namespace spacehil::fri
