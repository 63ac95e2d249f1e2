#pragma once
// FRI 1.15 wire codec: protobuf (Debian's libprotobuf) over our own schema (fri_1_15.proto),
// plus the checks KUKA's nanopb-based SDK makes or silently relies on: message identifiers,
// required fields, exactly 7 values per joint vector, the 1500-byte datagram limit.
// Encoding writes fields in ascending field number, as the SDK does, so the same content
// gives the same bytes. Messages are reused between calls: protobuf keeps the storage of
// sub-messages and repeated fields, so a warmed-up decode/encode does not allocate.
#include <cstddef>
#include <cstdint>
#include <span>

#include "spacehil/io/fri/fri_1_15.pb.h"

namespace spacehil::fri {

inline constexpr std::uint32_t kMonitoringMessageId = 0x245142;  // LBRMONITORMESSAGEID
inline constexpr std::uint32_t kCommandMessageId = 0x34001;      // LBRCOMMANDMESSAGEID
inline constexpr std::size_t kMaxDatagramBytes = 1500;  // FRI_{MONITOR,COMMAND}_MSG_MAX_SIZE
inline constexpr int kJoints = 7;                       // LBRState::NUMBER_OF_JOINTS
inline constexpr int kDefaultPort = 30200;

enum class CodecError {
  None,
  Empty,              // zero-length datagram
  Oversize,           // longer than kMaxDatagramBytes
  Malformed,          // not a protobuf message of this schema, or a required field missing
  WrongIdentifier,    // header.messageIdentifier is not the expected one
  WrongVectorLength,  // a JointValues or driveState without exactly 7 values
  BufferTooSmall,     // encode: output buffer shorter than the message
};

const char* to_string(CodecError error);

// Decode one datagram; `message` is overwritten (and keeps its storage for the next call).
CodecError decode(std::span<const std::uint8_t> datagram, FRIMonitoringMessage& message);
CodecError decode(std::span<const std::uint8_t> datagram, FRICommandMessage& message);

// Encode into `out`; returns the byte count, or 0 with `error` set. Checks the same rules as
// decode (identifier, required fields, 7-value vectors, <= 1500 bytes) before writing.
std::size_t encode(const FRIMonitoringMessage& message, std::span<std::uint8_t> out,
                   CodecError& error);
std::size_t encode(const FRICommandMessage& message, std::span<std::uint8_t> out,
                   CodecError& error);

// Helpers for the 7-slot joint vectors.
void set_joint_values(JointValues& values, const double* q7);
void get_joint_values(const JointValues& values, double* q7);

}  // namespace spacehil::fri
