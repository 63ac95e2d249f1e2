#pragma once
// A minimal FRI client for the controller tests, written from the facts sheet (sections 1, 7, 8)
// to behave exactly like KUKA's SDK with its default LBRClient, NOT from our controller's code:
//   - binds INADDR_ANY:<port> and, given no host, answers to the source of the newest datagram;
//   - per monitoring datagram: decode (any codec error, a wrong identifier or a vector without
//     7 values is fatal, as for step()); IDLE (or no connectionInfo): no reply, and the example
//     apps exit; otherwise count the non-IDLE message and reply when the count reaches
//     receiveMultiplier (0 or missing: 1), then reset the count;
//   - reply: MONITORING_*: jointPosition = monitorData.commandedJointPosition (echo);
//     COMMANDING_WAIT: = ipoData.jointPosition; COMMANDING_ACTIVE: = ipoData.jointPosition plus
//     the overlay; a missing ipoData.jointPosition in CW/CA is fatal (the SDK throws, SIGABRT);
//   - header: id 0x34001, own sequence counter from 0, +1 per reply actually sent, reflected =
//     the triggering message's sequence counter.
// Extras for the tests: replies may be sent late (without blocking reception), stopped, or
// replaced; every monitoring message is recorded with what it carried.
#include <arpa/inet.h>
#include <netinet/in.h>

#include <array>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <deque>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "spacehil/fri/fri_codec.hpp"

namespace spacehil::test {

// A UDP port that was free a moment ago (for a socket the code under test binds itself).
inline int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  socklen_t len = sizeof a;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

inline double mono_seconds() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct MonitoringRecord {
  std::uint32_t sequence = 0, reflected = 0;
  int state = 0, quality = 0, safety = 0;
  std::uint32_t send_period = 0, multiplier = 0;
  double t = 0.0;  // receive time, CLOCK_MONOTONIC
  double ipo[7] = {}, commanded[7] = {}, measured[7] = {};
  double tracking = 0.0;
  int ios = 0;        // readIORequest entries
  double io[10] = {};  // their values (digitalValue or analogValue)
  int drive = -1;  // common drive state of the 7 entries, -1 if they differ
  bool all_fields = false;  // every field the controller must send was there
};

struct CommandRecord {
  std::uint32_t sequence = 0, reflected = 0;
  int state = 0;   // state of the triggering message
  double t = 0.0;  // send time
  double q[7] = {};
};

class FakeFriClient {
 public:
  // Overlay added to the IPO setpoint in COMMANDING_ACTIVE (wire convention). t = the overlay's
  // own time: sendPeriod per COMMANDING_ACTIVE message since CA began (as KUKA's sine examples
  // step their phase by the sample time, not by the wall clock).
  using Overlay = std::function<void(double t, double* offset7)>;

  // Port 0: any free port (port() tells which), so that tests running at the same time on this
  // machine (other checkouts included) do not meet.
  explicit FakeFriClient(int port = 0) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_ANY);
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0)
      throw std::runtime_error("fake FRI client: cannot bind port " + std::to_string(port));
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    monitoring_.reserve(200000);
    commands_.reserve(200000);
    transitions_.reserve(1000);
  }
  ~FakeFriClient() {
    stop();
    ::close(fd_);
  }

  void set_overlay(Overlay f) {
    std::lock_guard<std::mutex> lock(mutex_);
    overlay_ = std::move(f);
  }
  // Changes every reply before it is sent (state of the triggering message, wire positions):
  // for clients that do NOT behave like the SDK.
  void set_tamper(std::function<void(int state, double* q7)> f) {
    std::lock_guard<std::mutex> lock(mutex_);
    tamper_ = std::move(f);
  }
  // Sends raw bytes from the client's own socket (its address and port).
  void send_raw(const std::vector<std::uint8_t>& bytes, const sockaddr_in& to) {
    ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  // Adds to every reply (after the SDK-like content), e.g. writeIORequest entries.
  void set_command_hook(std::function<void(const fri::FRIMonitoringMessage&, fri::FRICommandMessage&)> f) {
    std::lock_guard<std::mutex> lock(mutex_);
    hook_ = std::move(f);
  }
  void set_answer_delay(double seconds) { answer_delay_.store(seconds); }
  void set_answering(bool on) { answering_.store(on); }
  void set_exit_on_idle(bool on) { exit_on_idle_ = on; }

  // The thread runs SCHED_FIFO (priority 70, below the controller's 80) when permitted, as a
  // real FRI client would: on a loaded machine a normal thread misses 1 ms answer deadlines.
  int port() const { return port_; }

  void start() {
    thread_ = std::thread([this] {
      sched_param sp{};
      sp.sched_priority = 70;
      (void)pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
      loop();
    });
  }
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  // Waits up to `timeout` s for the predicate on the latest record; true when it held.
  bool wait_for(const std::function<bool(const MonitoringRecord&)>& pred, double timeout) {
    const double end = mono_seconds() + timeout;
    while (mono_seconds() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!monitoring_.empty() && pred(monitoring_.back())) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }
  bool wait_for_state(int state, double timeout) {
    return wait_for([state](const MonitoringRecord& r) { return r.state == state; }, timeout);
  }
  // Whether any message so far carried `state`, for a state that may last a single cycle (a
  // poll of the latest message can miss it on a loaded machine).
  bool wait_until_seen_state(int state, double timeout) {
    const double end = mono_seconds() + timeout;
    while (mono_seconds() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (const MonitoringRecord& r : monitoring_)
          if (r.state == state) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }
  bool exited() const { return exited_.load(); }

  // Copies (thread-safe).
  std::vector<MonitoringRecord> monitoring() {
    std::lock_guard<std::mutex> lock(mutex_);
    return monitoring_;
  }
  std::vector<CommandRecord> commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  std::vector<std::pair<int, int>> transitions() {
    std::lock_guard<std::mutex> lock(mutex_);
    return transitions_;
  }
  std::string fatal() {
    std::lock_guard<std::mutex> lock(mutex_);
    return fatal_;
  }
  std::string missing() {
    std::lock_guard<std::mutex> lock(mutex_);
    return missing_;
  }

 private:
  // A late reply (fixed storage: the reply path does not allocate, so that the allocation
  // test of the controller can run beside this thread).
  struct Pending {
    double due = 0.0;
    std::array<std::uint8_t, 1500> bytes{};
    std::size_t size = 0;
    sockaddr_in to{};
  };

  static bool has7(bool present, const fri::JointValues& v) { return present && v.value_size() == 7; }

  // Every field of section 4 that the controller side must fill (our brief: all of them, in
  // every state).
  std::string check_fields(const fri::FRIMonitoringMessage& m) {
    if (!m.has_robotinfo()) return "robotInfo";
    const auto& ri = m.robotinfo();
    if (!ri.has_safetystate() || ri.drivestate_size() != 7 || !ri.has_operationmode() || !ri.has_controlmode())
      return "robotInfo field";
    if (!m.has_monitordata()) return "monitorData";
    const auto& d = m.monitordata();
    if (!has7(d.has_measuredjointposition(), d.measuredjointposition())) return "measuredJointPosition";
    if (!has7(d.has_measuredtorque(), d.measuredtorque())) return "measuredTorque";
    if (!has7(d.has_commandedjointposition(), d.commandedjointposition())) return "commandedJointPosition";
    if (!has7(d.has_commandedtorque(), d.commandedtorque())) return "commandedTorque";
    if (!has7(d.has_externaltorque(), d.externaltorque())) return "externalTorque";
    if (!d.has_timestamp()) return "timestamp";
    if (!m.has_connectioninfo()) return "connectionInfo";
    const auto& c = m.connectioninfo();
    if (!c.has_sendperiod() || !c.has_receivemultiplier()) return "connectionInfo sendPeriod/receiveMultiplier";
    if (!m.has_ipodata()) return "ipoData";
    const auto& ipo = m.ipodata();
    if (!has7(ipo.has_jointposition(), ipo.jointposition())) return "ipoData.jointPosition";
    if (!ipo.has_clientcommandmode() || !ipo.has_overlaytype() || !ipo.has_trackingperformance())
      return "ipoData field";
    return {};
  }

  void send_now(const std::uint8_t* bytes, std::size_t size, const sockaddr_in& to) {
    ::sendto(fd_, bytes, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }

  void loop() {
    std::uint8_t buf[1600];
    fri::FRIMonitoringMessage m;
    fri::FRICommandMessage c;
    int last_state = 0;  // IDLE before the first message, as in the SDK
    int counter = 0;     // non-IDLE messages since the last reply
    std::uint32_t own_seq = 0;
    double ca_time = -1.0;
    std::deque<Pending> pending;
    while (!stop_.load()) {
      // Late replies due now.
      const double now0 = mono_seconds();
      while (!pending.empty() && pending.front().due <= now0) {
        send_now(pending.front().bytes.data(), pending.front().size, pending.front().to);
        pending.pop_front();
      }
      int timeout_ms = 20;
      if (!pending.empty())
        timeout_ms = std::max(0, static_cast<int>(std::ceil((pending.front().due - now0) * 1e3)));
      pollfd pfd{fd_, POLLIN, 0};
      if (::poll(&pfd, 1, timeout_ms) <= 0) continue;
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n <= 0) continue;
      const double t = mono_seconds();
      const fri::CodecError err = fri::decode(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)), m);
      if (err != fri::CodecError::None) {
        std::lock_guard<std::mutex> lock(mutex_);
        fatal_ = std::string("step() fails: ") + fri::to_string(err);
        break;
      }
      MonitoringRecord r;
      r.sequence = m.header().sequencecounter();
      r.reflected = m.header().reflectedsequencecounter();
      r.state = m.has_connectioninfo() ? m.connectioninfo().sessionstate() : 0;
      r.quality = m.connectioninfo().quality();
      r.send_period = m.connectioninfo().sendperiod();
      r.multiplier = m.connectioninfo().receivemultiplier();
      r.safety = m.robotinfo().safetystate();
      r.t = t;
      fri::get_joint_values(m.ipodata().jointposition(), r.ipo);
      fri::get_joint_values(m.monitordata().commandedjointposition(), r.commanded);
      fri::get_joint_values(m.monitordata().measuredjointposition(), r.measured);
      r.tracking = m.ipodata().trackingperformance();
      r.ios = std::min(10, m.monitordata().readiorequest_size());
      for (int i = 0; i < r.ios; ++i) {
        const auto& v = m.monitordata().readiorequest(i);
        r.io[i] = v.type() == fri::ANALOG ? v.analogvalue() : static_cast<double>(v.digitalvalue());
      }
      if (m.robotinfo().drivestate_size() == 7) {
        r.drive = m.robotinfo().drivestate(0);
        for (int i = 1; i < 7; ++i)
          if (m.robotinfo().drivestate(i) != r.drive) r.drive = -1;
      }
      const std::string miss = check_fields(m);
      r.all_fields = miss.empty();
      Overlay overlay;
      std::function<void(int, double*)> tamper;
      std::function<void(const fri::FRIMonitoringMessage&, fri::FRICommandMessage&)> hook;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        tamper = tamper_;
        hook = hook_;
        monitoring_.push_back(r);
        if (!miss.empty() && missing_.empty())
          missing_ = miss + " missing in state " + std::to_string(r.state);
        if (r.state != last_state) transitions_.emplace_back(last_state, r.state);
        overlay = overlay_;
      }
      last_state = r.state;
      if (r.state == 0 || r.state > 4) {  // IDLE or unknown: no reply
        if (exit_on_idle_) break;
        continue;
      }
      ++counter;
      const int multiplier = r.multiplier == 0 ? 1 : static_cast<int>(r.multiplier);
      double q[7];
      if (r.state == 1 || r.state == 2) {
        ca_time = -1.0;
        fri::get_joint_values(m.monitordata().commandedjointposition(), q);
      } else {
        if (!m.ipodata().has_jointposition()) {
          std::lock_guard<std::mutex> lock(mutex_);
          fatal_ = "ipoData.jointPosition missing in COMMANDING_*: the SDK aborts";
          break;
        }
        fri::get_joint_values(m.ipodata().jointposition(), q);
        if (r.state == 4) {
          ca_time = ca_time < 0.0 ? 0.0 : ca_time + 1e-3 * r.send_period;
          double off[7] = {};
          if (overlay) overlay(ca_time, off);
          for (int i = 0; i < 7; ++i) q[i] += off[i];
        } else {
          ca_time = -1.0;
        }
      }
      if (tamper) tamper(r.state, q);
      if (counter < multiplier) continue;
      counter = 0;
      if (!answering_.load()) continue;
      c.Clear();
      c.mutable_header()->set_messageidentifier(fri::kCommandMessageId);
      c.mutable_header()->set_sequencecounter(own_seq);
      c.mutable_header()->set_reflectedsequencecounter(r.sequence);
      fri::set_joint_values(*c.mutable_commanddata()->mutable_jointposition(), q);
      if (hook) hook(m, c);
      std::uint8_t out[1500];
      fri::CodecError e2 = fri::CodecError::None;
      const std::size_t k = fri::encode(c, std::span<std::uint8_t>(out, sizeof out), e2);
      CommandRecord cr;
      cr.sequence = own_seq;
      cr.reflected = r.sequence;
      cr.state = r.state;
      cr.t = t;
      for (int i = 0; i < 7; ++i) cr.q[i] = q[i];
      ++own_seq;
      const double delay = answer_delay_.load();
      if (delay > 0.0) {
        Pending p;
        p.due = t + delay;
        std::copy(out, out + k, p.bytes.begin());
        p.size = k;
        p.to = from;
        pending.push_back(p);
      } else {
        send_now(out, k, from);
      }
      std::lock_guard<std::mutex> lock(mutex_);
      commands_.push_back(cr);
    }
    exited_.store(true);
  }

  int fd_ = -1;
  int port_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false}, answering_{true}, exited_{false};
  std::atomic<double> answer_delay_{0.0};
  bool exit_on_idle_ = true;
  std::mutex mutex_;
  Overlay overlay_;
  std::function<void(int, double*)> tamper_;
  std::function<void(const fri::FRIMonitoringMessage&, fri::FRICommandMessage&)> hook_;
  std::vector<MonitoringRecord> monitoring_;
  std::vector<CommandRecord> commands_;
  std::vector<std::pair<int, int>> transitions_;
  std::string fatal_, missing_;
};

}  // namespace spacehil::test
