#pragma once
// The robot application's console: the text commands with which a user (stdin) or a script
// (the control port, UDP on loopback) drives the test-bed's Sunrise-like robot application,
// as `spacehil testbed` offers them:
//   start | stop                    the FRI overlay motion
//   safety-stop [0|1|2]             SAFETY_STOP_LEVEL_0..2 (default 0); release
//   quit                            close the session
//   status                          state, quality, safety, sequence, answers
#include <atomic>
#include <string>

#include "spacehil/fri/fri_controller.hpp"

namespace spacehil::fri {

// Applies one command line to the controller (thread-safe requests) and returns the reply: "ok:
// ..." or "error: ..." naming what was wrong; "" for an empty line. `quit` is set by "quit".
std::string apply_application_command(const std::string& line, FriController& c,
                                      std::atomic<bool>& quit);

// A UDP socket bound to 127.0.0.1:port for command lines (one per datagram, the reply sent
// back). Throws std::runtime_error naming the port and the reason when it cannot be bound.
int open_control_socket(int port);

}  // namespace spacehil::fri
