#pragma once
// Runs the built `spacehil` binary (macro SPACEHIL_CLI) for the CLI tests.
#include <string>

namespace spacehil::test {

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

// `spacehil <args>`; args pass through the shell as written. stdout and stderr separately.
CliRun run_cli(const std::string& args);

// Standard output of a shell command (other tools: python3, ffprobe); empty if it cannot start.
std::string shell_output(const std::string& command);

}  // namespace spacehil::test
