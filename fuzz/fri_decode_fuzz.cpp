// libFuzzer target for the FRI 1.15 decoders (fuzz/CMakeLists.txt builds it twice with clang and
// ASan/UBSan: SPACEHIL_FUZZ_COMMAND=0 for the monitoring decoder the client runs on every
// datagram, =1 for the command decoder the test-bed controller runs). Besides "no crash, no
// sanitizer report" it checks what an accepted message promises (the SDK's 7-slot vectors) and
// that accepted input re-encodes to a message that decodes and re-encodes to the same bytes.
#include <array>
#include <cstdint>
#include <cstring>

#include "spacehil/fri/fri_codec.hpp"

#ifndef SPACEHIL_FUZZ_COMMAND
#define SPACEHIL_FUZZ_COMMAND 0
#endif

namespace {

using namespace spacehil::fri;

#if SPACEHIL_FUZZ_COMMAND
using Message = FRICommandMessage;
constexpr std::uint32_t kId = kCommandMessageId;
bool vectors_ok(const Message& m) {
  if (!m.has_commanddata()) return true;
  const auto& c = m.commanddata();
  return (!c.has_jointposition() || c.jointposition().value_size() == kJoints) &&
         (!c.has_jointtorque() || c.jointtorque().value_size() == kJoints);
}
#else
using Message = FRIMonitoringMessage;
constexpr std::uint32_t kId = kMonitoringMessageId;
bool vectors_ok(const Message& m) {
  const auto seven = [](bool has, const JointValues& v) { return !has || v.value_size() == kJoints; };
  if (m.has_monitordata()) {
    const auto& d = m.monitordata();
    if (!seven(d.has_measuredjointposition(), d.measuredjointposition()) ||
        !seven(d.has_measuredtorque(), d.measuredtorque()) ||
        !seven(d.has_commandedjointposition(), d.commandedjointposition()) ||
        !seven(d.has_commandedtorque(), d.commandedtorque()) ||
        !seven(d.has_externaltorque(), d.externaltorque()))
      return false;
  }
  if (m.has_ipodata() && !seven(m.ipodata().has_jointposition(), m.ipodata().jointposition()))
    return false;
  const int drives = m.has_robotinfo() ? m.robotinfo().drivestate_size() : 0;
  return drives == 0 || drives == kJoints;
}
#endif

// Reused between inputs, as the client reuses its messages.
Message g_message, g_again;
std::array<std::uint8_t, kMaxDatagramBytes> g_first, g_second;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (decode(std::span<const std::uint8_t>(data, size), g_message) != CodecError::None) return 0;
  if (size == 0 || size > kMaxDatagramBytes) __builtin_trap();
  if (g_message.header().messageidentifier() != kId || !vectors_ok(g_message)) __builtin_trap();
  CodecError e = CodecError::None;
  const std::size_t n = encode(g_message, g_first, e);
  // Re-encoding writes JointValues unpacked (5 bytes more per packed vector), so an accepted
  // datagram near 1500 bytes may not fit any more; every other refusal would be a codec bug.
  if (e == CodecError::Oversize) return 0;
  if (e != CodecError::None || n == 0) __builtin_trap();
  if (decode(std::span<const std::uint8_t>(g_first.data(), n), g_again) != CodecError::None)
    __builtin_trap();
  const std::size_t m = encode(g_again, g_second, e);
  if (e != CodecError::None || m != n || std::memcmp(g_first.data(), g_second.data(), n) != 0)
    __builtin_trap();
  return 0;
}
