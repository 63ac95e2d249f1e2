#pragma once
// The UDP side of the FRI controller (the virtual test-bed playing the KUKA Sunrise cabinet) and
// the seeded fault injection on its link.
//
// Socket (facts sheet section 1): UDP over IPv4, one message per datagram, at most 1500 bytes.
// The controller binds its own port on all interfaces and sends every monitoring message to
// <client host>:<client port>. A client given a host connect()s to <host>:<its own port>, so the
// kernel drops anything that does not come FROM that port number: by default the controller's
// own port is therefore the client's port (30200 -> 30200). Exception: when the client is on
// this host (a loopback client address) the client itself holds that port (it binds
// INADDR_ANY:<port> without SO_REUSEADDR), so the default becomes <port> + 1; such a client must
// be started without a host (then it replies to the source of the newest datagram, section 1).
// Receiving: non-blocking, each datagram with its kernel arrival time (SO_TIMESTAMPNS, mapped
// to CLOCK_MONOTONIC), so the answer latency does not depend on when the loop drains the socket.
//
// Fault injection (LinkFaults): for each direction independently, every datagram is lost with
// probability `loss`, otherwise held back for delay + U(0, jitter) seconds (independent per
// datagram, so jitter larger than the send period reorders datagrams, as netem does). One
// std::mt19937_64 per direction seeded from LinkFaults::seed: the same seed and traffic give
// the same faults. Held datagrams wait in a DelayLine of fixed capacity (no allocation after
// construction); a full line drops the datagram and counts it.
#include <netinet/in.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "spacehil/fri/fri_codec.hpp"

namespace spacehil::fri {

struct LinkFault {
  double delay = 0.0;   // s, fixed delay of every datagram
  double jitter = 0.0;  // s, plus U(0, jitter)
  double loss = 0.0;    // probability a datagram is lost
  bool active() const { return delay > 0.0 || jitter > 0.0 || loss > 0.0; }
};

struct LinkFaults {
  LinkFault to_client;    // monitoring messages (controller -> client)
  LinkFault from_client;  // command messages (client -> controller)
  std::uint64_t seed = 1;
};

// Throws std::invalid_argument naming the field for negative or non-finite values or a loss
// outside [0, 1].
void validate(const LinkFaults& faults);

struct Datagram {
  std::array<std::uint8_t, kMaxDatagramBytes> bytes{};
  std::size_t size = 0;
  double arrival = 0.0;  // s, CLOCK_MONOTONIC: kernel arrival (inbound) or hand-over (outbound)
  double due = 0.0;      // s, CLOCK_MONOTONIC: when it leaves the delay line
  bool used = false;
};

// Datagrams waiting for their due time. Fixed capacity; earliest-due first.
class DelayLine {
 public:
  explicit DelayLine(std::size_t capacity) : slots_(capacity) {}
  // False (and nothing stored) when full.
  bool push(const std::uint8_t* data, std::size_t size, double arrival, double due);
  // The earliest datagram with due <= now, if any; it stays valid until the next push.
  const Datagram* pop_due(double now);
  double next_due() const;  // +inf when empty
  std::size_t size() const { return count_; }

 private:
  std::vector<Datagram> slots_;
  std::size_t count_ = 0;
};

// Draws the fault of one direction.
class FaultDraw {
 public:
  FaultDraw(const LinkFault& fault, std::uint64_t seed) : fault_(fault), rng_(seed) {}
  bool active() const { return fault_.active(); }
  // True if the datagram is lost; otherwise `delay` is set.
  bool lose(double& delay);

 private:
  LinkFault fault_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
};

// Non-blocking UDP/IPv4 socket bound to 0.0.0.0:<port>.
class UdpSocket {
 public:
  // Throws std::runtime_error naming the port and the reason (for example "UDP port 30200 is
  // already in use").
  explicit UdpSocket(int port);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  int port() const { return port_; }  // the bound port (resolved when 0 was asked for)
  // False on a send error other than a full buffer (errno kept).
  bool send_to(const std::uint8_t* data, std::size_t size, const sockaddr_in& to);
  // One datagram, or -1 when none is waiting (a longer one is truncated to `capacity`). `arrival` is the kernel's receive time on the
  // CLOCK_MONOTONIC scale (or the current time when the kernel gave none).
  long receive(std::uint8_t* buffer, std::size_t capacity, sockaddr_in& from, double& arrival);
  // ICMP "port unreachable" errors for datagrams we sent (IP_RECVERR): nothing accepted them at
  // their destination. Reads the error queue; cumulative count and the latest destination.
  void drain_errors();
  std::uint64_t unreachable() const { return unreachable_; }
  const sockaddr_in& last_unreachable() const { return last_unreachable_; }

 private:
  int fd_ = -1;
  int port_ = 0;
  std::uint64_t unreachable_ = 0;
  sockaddr_in last_unreachable_{};
};

// IPv4 address of a dotted quad or a host name (resolved once, at setup). Throws
// std::invalid_argument naming the host.
sockaddr_in resolve_ipv4(const std::string& host, int port);
bool is_loopback(const sockaddr_in& address);
bool same_endpoint(const sockaddr_in& a, const sockaddr_in& b);
std::string to_string(const sockaddr_in& address);

}  // namespace spacehil::fri
