#include "spacehil/fri/robot_application_console.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace spacehil::fri {

std::string apply_application_command(const std::string& line, FriController& c,
                                      std::atomic<bool>& quit) {
  std::istringstream is(line);
  std::string word, arg;
  is >> word >> arg;
  if (word.empty()) return "";
  if (word == "start") {
    c.request_overlay_start();
    return "ok: overlay start requested";
  }
  if (word == "stop") {
    c.request_overlay_stop();
    return "ok: overlay stop requested";
  }
  if (word == "safety-stop") {
    int level = 0;
    if (!arg.empty() && !(arg == "0" || arg == "1" || arg == "2"))
      return "error: safety-stop takes 0, 1 or 2 (SAFETY_STOP_LEVEL_0..2), not '" + arg + "'";
    if (!arg.empty()) level = arg[0] - '0';
    c.request_safety_stop(static_cast<SafetyState>(SAFETY_STOP_LEVEL_0 + level));
    return "ok: safety stop level " + std::to_string(level);
  }
  if (word == "release") {
    c.request_safety_release();
    return "ok: safety stop release requested";
  }
  if (word == "quit") {
    quit.store(true);
    return "ok: closing the session";
  }
  if (word == "status") {
    const FriCounters& k = c.counters();
    std::ostringstream os;
    os << "state " << FRISessionState_Name(static_cast<FRISessionState>(k.state.load())) << " quality "
       << FRIConnectionQuality_Name(static_cast<FRIConnectionQuality>(k.quality.load()))
       << " safety " << k.safety.load() << " seq " << k.sequence.load() << " answers "
       << k.answers.load() << " on_time " << k.on_time.load();
    return os.str();
  }
  return "error: unknown command '" + word + "' (start, stop, safety-stop [0|1|2], release, quit, status)";
}

int open_control_socket(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) {
    const std::string why = std::strerror(errno);
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot bind the control port 127.0.0.1:" + std::to_string(port) + ": " +
                             why);
  }
  return fd;
}

}  // namespace spacehil::fri
