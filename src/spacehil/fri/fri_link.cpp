#include "spacehil/fri/fri_link.hpp"

#include <linux/errqueue.h>

#include "spacehil/util/clock.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <stdexcept>

namespace spacehil::fri {
namespace {


void check_fault(const LinkFault& f, const std::string& name) {
  auto bad = [&](const char* what) {
    throw std::invalid_argument("link fault " + name + ": " + what);
  };
  if (!std::isfinite(f.delay) || f.delay < 0.0) bad("delay must be >= 0 s");
  if (!std::isfinite(f.jitter) || f.jitter < 0.0) bad("jitter must be >= 0 s");
  if (!std::isfinite(f.loss) || f.loss < 0.0 || f.loss > 1.0) bad("loss must be in [0, 1]");
}

}  // namespace

void validate(const LinkFaults& faults) {
  check_fault(faults.to_client, "to the client");
  check_fault(faults.from_client, "from the client");
}

bool DelayLine::push(const std::uint8_t* data, std::size_t size, double arrival, double due) {
  if (size > kMaxDatagramBytes) return false;
  for (Datagram& d : slots_) {
    if (d.used) continue;
    std::memcpy(d.bytes.data(), data, size);
    d.size = size;
    d.arrival = arrival;
    d.due = due;
    d.used = true;
    ++count_;
    return true;
  }
  return false;
}

const Datagram* DelayLine::pop_due(double now) {
  Datagram* best = nullptr;
  for (Datagram& d : slots_) {
    if (d.used && d.due <= now && (best == nullptr || d.due < best->due)) best = &d;
  }
  if (best != nullptr) {
    best->used = false;
    --count_;
  }
  return best;
}

double DelayLine::next_due() const {
  double t = std::numeric_limits<double>::infinity();
  for (const Datagram& d : slots_)
    if (d.used && d.due < t) t = d.due;
  return t;
}

bool FaultDraw::lose(double& delay) {
  delay = 0.0;
  if (!fault_.active()) return false;
  if (fault_.loss > 0.0 && u_(rng_) < fault_.loss) return true;
  delay = fault_.delay + (fault_.jitter > 0.0 ? fault_.jitter * u_(rng_) : 0.0);
  return false;
}

UdpSocket::UdpSocket(int port) {
  if (port < 0 || port > 65535)
    throw std::invalid_argument("UDP port " + std::to_string(port) + " is outside 0..65535");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("cannot open a UDP socket: ") + std::strerror(errno));
  // Kernel receive time stamps: the answer latency is measured at arrival, not at drain time.
  const int on = 1;
  (void)::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  // ICMP errors for our datagrams (port unreachable: nothing accepts them at the client's
  // address): without IP_RECVERR an unconnected socket never hears of them, and the controller
  // could not tell "no client" from "a silent client" (the diagnosis in fri_controller.hpp).
  (void)::setsockopt(fd_, IPPROTO_IP, IP_RECVERR, &on, sizeof on);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) < 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    if (e == EADDRINUSE)
      throw std::runtime_error("UDP port " + std::to_string(port) +
                               " is already in use (another test-bed, or an FRI client on this "
                               "host: choose the controller's port with --local-port)");
    throw std::runtime_error("cannot bind UDP port " + std::to_string(port) + ": " + std::strerror(e));
  }
  socklen_t len = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpSocket::drain_errors() {
  // The error queue holds one entry per ICMP error (IP_RECVERR); each is one unreachable
  // datagram of ours. Read and dropped: the count is what the diagnosis needs.
  std::uint8_t payload[64];
  alignas(cmsghdr) char control[256];
  for (int k = 0; k < 64; ++k) {
    iovec iov{payload, sizeof payload};
    sockaddr_in to{};
    msghdr msg{};
    msg.msg_name = &to;
    msg.msg_namelen = sizeof to;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    if (::recvmsg(fd_, &msg, MSG_ERRQUEUE | MSG_DONTWAIT) < 0) break;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != IPPROTO_IP || c->cmsg_type != IP_RECVERR) continue;
      sock_extended_err e;
      std::memcpy(&e, CMSG_DATA(c), sizeof e);
      if (e.ee_origin == SO_EE_ORIGIN_ICMP && e.ee_errno == ECONNREFUSED) {
        ++unreachable_;
        last_unreachable_ = to;
      }
    }
  }
}

bool UdpSocket::send_to(const std::uint8_t* data, std::size_t size, const sockaddr_in& to) {
  ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  if (n < 0 && errno == ECONNREFUSED) {
    // The socket's pending error of an earlier datagram (IP_RECVERR), not this one's: count it
    // (from the error queue) and send again.
    drain_errors();
    n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  if (n == static_cast<ssize_t>(size)) return true;
  // A full socket buffer loses the datagram as a congested network would; ICMP "port
  // unreachable" from a client that is not running yet shows as ECONNREFUSED: both are normal.
  return n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ECONNREFUSED || errno == ENOBUFS);
}

long UdpSocket::receive(std::uint8_t* buffer, std::size_t capacity, sockaddr_in& from, double& arrival) {
  iovec iov{buffer, capacity};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr msg{};
  for (;;) {
    msg = msghdr{};
    msg.msg_name = &from;
    msg.msg_namelen = sizeof from;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      // EAGAIN: nothing waiting. ECONNREFUSED: an earlier send met a closed port; not ours.
      if (errno == ECONNREFUSED) {
        drain_errors();
        continue;
      }
      return -1;
    }
    const double mono = monotonic_seconds();
    arrival = mono;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        const double real = static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
        const double t = mono - (realtime_seconds() - real);  // the same instant on the monotonic scale
        if (t <= mono) arrival = t;
      }
    }
    // Truncated (longer than the buffer): report the buffer's length; with a buffer longer
    // than 1500 bytes the codec then rejects it as oversize.
    if (msg.msg_flags & MSG_TRUNC) return static_cast<long>(capacity);
    return static_cast<long>(n);
  }
}

sockaddr_in resolve_ipv4(const std::string& host, int port) {
  if (port < 1 || port > 65535)
    throw std::invalid_argument("UDP port " + std::to_string(port) + " is outside 1..65535");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) == 1) return a;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &res);
  if (rc != 0 || res == nullptr)
    throw std::invalid_argument("cannot resolve the client host '" + host + "': " + gai_strerror(rc));
  a.sin_addr = reinterpret_cast<const sockaddr_in*>(res->ai_addr)->sin_addr;
  ::freeaddrinfo(res);
  return a;
}

bool is_loopback(const sockaddr_in& address) {
  return (ntohl(address.sin_addr.s_addr) >> 24) == 127;
}

bool same_endpoint(const sockaddr_in& a, const sockaddr_in& b) {
  return a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}

std::string to_string(const sockaddr_in& address) {
  char buf[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &address.sin_addr, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(ntohs(address.sin_port));
}

}  // namespace spacehil::fri
