#include "support/fri_fake.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>

namespace spacehil::test {

UdpSocket::UdpSocket() {
  fd_ = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
}

UdpSocket::~UdpSocket() { close(fd_); }

void UdpSocket::send_to(const FriBytes& b, int port) const {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
}

long UdpSocket::receive(std::uint8_t* buf, std::size_t cap, double timeout) const {
  pollfd p{fd_, POLLIN, 0};
  if (poll(&p, 1, static_cast<int>(timeout * 1000)) <= 0) return -1;
  return static_cast<long>(recv(fd_, buf, cap, 0));
}

bool UdpSocket::receive(fri::FRICommandMessage& command, double timeout) const {
  std::array<std::uint8_t, 2048> buf{};
  const long n = receive(buf.data(), buf.size(), timeout);
  return n >= 0 && fri::decode(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)),
                               command) == fri::CodecError::None;
}

FriBytes monitoring(const Mon& x) {
  using namespace fri;
  FRIMonitoringMessage m;
  m.mutable_header()->set_messageidentifier(kMonitoringMessageId);
  m.mutable_header()->set_sequencecounter(x.seq);
  m.mutable_header()->set_reflectedsequencecounter(0);
  m.mutable_robotinfo()->set_safetystate(x.safety);
  auto* d = m.mutable_monitordata();
  set_joint_values(*d->mutable_measuredjointposition(), x.measured.data());
  set_joint_values(*d->mutable_commandedjointposition(), x.commanded.data());
  set_joint_values(*d->mutable_measuredtorque(), x.torque.data());
  if (x.stamp >= 0.0) {
    const double sec = std::floor(x.stamp);
    d->mutable_timestamp()->set_sec(static_cast<std::uint32_t>(sec));
    d->mutable_timestamp()->set_nanosec(static_cast<std::uint32_t>(std::llround((x.stamp - sec) * 1e9)));
  }
  auto* c = m.mutable_connectioninfo();
  c->set_sessionstate(x.state);
  c->set_quality(x.quality);
  c->set_sendperiod(x.send_period_ms);
  c->set_receivemultiplier(x.multiplier);
  if (x.with_ipo) set_joint_values(*m.mutable_ipodata()->mutable_jointposition(), x.ipo.data());
  m.mutable_ipodata()->set_clientcommandmode(x.mode);
  for (const std::string& name : x.requested) m.add_requestedtransformations()->set_name(name);
  FriBytes out(kMaxDatagramBytes);
  CodecError e = CodecError::None;
  out.resize(encode(m, out, e));
  return out;
}

int free_udp_port() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

FriQ joint_positions(const fri::JointValues& v) {
  FriQ q{};
  fri::get_joint_values(v, q.data());
  return q;
}

}  // namespace spacehil::test
