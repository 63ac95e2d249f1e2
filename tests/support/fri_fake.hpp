#pragma once
// Pieces of a fake FRI robot controller for the tests (tests/fri/test_fri_robot.cpp,
// tests/apps/test_cli_fri.cpp): a loopback UDP socket and monitoring messages built with the
// codec from a few numbers.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "spacehil/fri/fri_codec.hpp"

namespace spacehil::test {

using FriQ = std::array<double, 7>;
using FriBytes = std::vector<std::uint8_t>;

class UdpSocket {
 public:
  UdpSocket();  // bound to 127.0.0.1 on a free port
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  int port() const { return port_; }
  int fd() const { return fd_; }
  void send_to(const FriBytes& datagram, int port) const;  // to 127.0.0.1:port
  // One datagram within `timeout` seconds: its size, or -1.
  long receive(std::uint8_t* buffer, std::size_t capacity, double timeout) const;
  // One datagram decoded as a command message; false on timeout or a decoding error.
  bool receive(fri::FRICommandMessage& command, double timeout) const;

 private:
  int fd_ = -1;
  int port_ = 0;
};

// The content of one monitoring message (KUKA joint convention).
struct Mon {
  std::uint32_t seq = 0;
  fri::FRISessionState state = fri::MONITORING_WAIT;
  fri::FRIConnectionQuality quality = fri::EXCELLENT;
  fri::SafetyState safety = fri::NORMAL_OPERATION;
  fri::ClientCommandMode mode = fri::POSITION;
  FriQ measured{}, commanded{}, ipo{}, torque{};
  bool with_ipo = true;
  std::uint32_t send_period_ms = 1;
  std::uint32_t multiplier = 1;
  double stamp = -1.0;  // s, monitorData.timestamp when >= 0
  std::vector<std::string> requested;  // requestedTransformations (names)
};

FriBytes monitoring(const Mon& content);
// A UDP port free right now (bound on all interfaces and released), for a child process.
int free_udp_port();
FriQ joint_positions(const fri::JointValues& values);

}  // namespace spacehil::test
