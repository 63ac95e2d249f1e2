// Writes the seed corpus of the FRI fuzz targets: valid messages of every session state and
// every schema field, so that libFuzzer starts from the messages a controller and a client
// really exchange. Usage: make_fri_corpus MONITORING_DIR COMMAND_DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/fri_samples.hpp"

namespace {

using namespace spacehil;

template <class M>
bool write(const std::filesystem::path& dir, const std::string& name, const M& m) {
  std::vector<std::uint8_t> out(fri::kMaxDatagramBytes);
  fri::CodecError e = fri::CodecError::None;
  const std::size_t n = fri::encode(m, out, e);
  if (e != fri::CodecError::None) {
    std::fprintf(stderr, "make_fri_corpus: %s: %s\n", name.c_str(), fri::to_string(e));
    return false;
  }
  std::ofstream f(dir / name, std::ios::binary);
  f.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(n));
  return static_cast<bool>(f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_fri_corpus MONITORING_DIR COMMAND_DIR\n");
    return 2;
  }
  const std::filesystem::path mon = argv[1], cmd = argv[2];
  std::filesystem::create_directories(mon);
  std::filesystem::create_directories(cmd);
  bool ok = write(mon, "example", test::fri_example_monitoring());
  ok &= write(mon, "full_all_fields", test::fri_full_monitoring(true));
  for (int s = fri::IDLE; s <= fri::COMMANDING_ACTIVE; ++s) {
    fri::FRIMonitoringMessage m = test::fri_full_monitoring(false);
    m.mutable_connectioninfo()->set_sessionstate(static_cast<fri::FRISessionState>(s));
    m.mutable_connectioninfo()->set_receivemultiplier(3);
    ok &= write(mon, "full_state_" + std::to_string(s), m);
  }
  ok &= write(cmd, "example", test::fri_example_command());
  fri::FRICommandMessage header_only = test::fri_example_command();
  header_only.clear_commanddata();
  ok &= write(cmd, "header_only", header_only);
  ok &= write(cmd, "full", test::fri_full_command(false));
  ok &= write(cmd, "full_all_fields", test::fri_full_command(true));
  return ok ? 0 : 1;
}
