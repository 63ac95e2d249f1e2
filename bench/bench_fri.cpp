// KUKA FRI 1.15 codec (issue 5): encode + decode of a full monitoring message (~470 bytes, as a
// controller sends it in COMMANDING_ACTIVE) and a full command message (positions, torques and
// a wrench), with messages reused as the client reuses them. Peers in the same run: a memcpy of
// the same bytes (the floor of any codec) and BM_ModelPlantIteration (bench_loop.cpp), the
// loop's own work per cycle.
#include <benchmark/benchmark.h>

#include <cstring>
#include <vector>

#include "spacehil/fri/fri_codec.hpp"
#include "support/fri_samples.hpp"

using namespace spacehil;

namespace {

struct FriBytes {
  fri::FRIMonitoringMessage monitoring = test::fri_full_monitoring(false);
  fri::FRICommandMessage command = test::fri_full_command(false);
  fri::FRICommandMessage client_answer = test::fri_example_command();  // 7 positions, 77 bytes
  std::vector<std::uint8_t> monitoring_bytes, command_bytes, out;
  FriBytes() : out(fri::kMaxDatagramBytes) {
    monitoring_bytes = encode_to_vector(monitoring);
    command_bytes = encode_to_vector(command);
  }
  template <class M>
  std::vector<std::uint8_t> encode_to_vector(const M& m) {
    fri::CodecError e = fri::CodecError::None;
    const std::size_t n = fri::encode(m, out, e);
    return std::vector<std::uint8_t>(out.begin(), out.begin() + static_cast<long>(n));
  }
};

void BM_FriDecodeMonitoring(benchmark::State& st) {
  FriBytes b;
  fri::FRIMonitoringMessage m;
  for (auto _ : st) benchmark::DoNotOptimize(fri::decode(b.monitoring_bytes, m));
  st.counters["bytes"] = static_cast<double>(b.monitoring_bytes.size());
}
BENCHMARK(BM_FriDecodeMonitoring);

void BM_FriEncodeMonitoring(benchmark::State& st) {
  FriBytes b;
  fri::CodecError e = fri::CodecError::None;
  for (auto _ : st) {
    benchmark::DoNotOptimize(fri::encode(b.monitoring, b.out, e));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FriEncodeMonitoring);

void BM_FriDecodeCommand(benchmark::State& st) {
  FriBytes b;
  fri::FRICommandMessage m;
  for (auto _ : st) benchmark::DoNotOptimize(fri::decode(b.command_bytes, m));
  st.counters["bytes"] = static_cast<double>(b.command_bytes.size());
}
BENCHMARK(BM_FriDecodeCommand);

void BM_FriEncodeCommand(benchmark::State& st) {
  FriBytes b;
  fri::CodecError e = fri::CodecError::None;
  for (auto _ : st) {
    benchmark::DoNotOptimize(fri::encode(b.command, b.out, e));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FriEncodeCommand);

// The target: both messages encoded and decoded, <= 2 us together.
void BM_FriEncodeDecodeBoth(benchmark::State& st) {
  FriBytes b;
  fri::FRIMonitoringMessage m;
  fri::FRICommandMessage c;
  fri::CodecError e = fri::CodecError::None;
  for (auto _ : st) {
    benchmark::DoNotOptimize(fri::encode(b.monitoring, b.out, e));
    benchmark::DoNotOptimize(fri::decode(b.monitoring_bytes, m));
    benchmark::DoNotOptimize(fri::encode(b.command, b.out, e));
    benchmark::DoNotOptimize(fri::decode(b.command_bytes, c));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FriEncodeDecodeBoth);

// What the client does per cycle: decode the monitoring message, build and encode its answer.
void BM_FriClientCycle(benchmark::State& st) {
  FriBytes b;
  fri::FRIMonitoringMessage m;
  fri::CodecError e = fri::CodecError::None;
  double q[fri::kJoints];
  for (auto _ : st) {
    fri::decode(b.monitoring_bytes, m);
    fri::get_joint_values(m.ipodata().jointposition(), q);
    b.client_answer.mutable_header()->set_reflectedsequencecounter(m.header().sequencecounter());
    fri::set_joint_values(*b.client_answer.mutable_commanddata()->mutable_jointposition(), q);
    benchmark::DoNotOptimize(fri::encode(b.client_answer, b.out, e));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FriClientCycle);

// Peer: copying the same bytes (monitoring + command) once each way.
void BM_FriMemcpyPeer(benchmark::State& st) {
  FriBytes b;
  std::vector<std::uint8_t> sink(fri::kMaxDatagramBytes);
  for (auto _ : st) {
    std::memcpy(sink.data(), b.monitoring_bytes.data(), b.monitoring_bytes.size());
    benchmark::ClobberMemory();
    std::memcpy(b.out.data(), sink.data(), b.monitoring_bytes.size());
    benchmark::ClobberMemory();
    std::memcpy(sink.data(), b.command_bytes.data(), b.command_bytes.size());
    benchmark::ClobberMemory();
    std::memcpy(b.out.data(), sink.data(), b.command_bytes.size());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FriMemcpyPeer);

}  // namespace
