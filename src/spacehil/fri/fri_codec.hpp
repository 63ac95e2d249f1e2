#pragma once
// FRI 1.15 wire codec: protobuf (Debian's libprotobuf) over our own schema (fri_1_15.proto),
// plus the checks KUKA's nanopb-based SDK makes or silently relies on: message identifiers,
// required fields, exactly 7 values per joint vector, the SDK's fixed buffer sizes, the
// 1500-byte datagram limit (facts sheet shared/reference/kuka_fri_protocol.md, sections 1-6).
// Encoding writes fields in ascending field number, as the SDK does, so the same content
// gives the same bytes (JointValues unpacked, CartesianVector/Transformation.matrix packed, §2).
// Decoding accepts packed and unpacked arrays alike.
//
// Allocation: messages are reused between calls; protobuf keeps the storage of sub-messages,
// repeated fields and strings on Clear(), so a warmed-up decode/encode of messages of the same
// shape does not touch the heap (tests/fri/test_fri_codec.cpp counts it). Two things still
// allocate: a string or repeated field that grows beyond what it held before, and unknown
// length-delimited fields (protobuf keeps each in a new std::string; a 1.15 controller sends
// none). Unknown varint/fixed fields reuse the unknown-field vector once it has grown.
//
// Unknown enum values: proto2 enums are closed, so protobuf moves an out-of-range value (a
// safetyState of 7, say) to the unknown fields and reports the field as absent. A reader
// would then take "no safety state" for "normal". The decoder therefore rejects any datagram
// where a field number of the schema turns up among the unknown fields (an enum value outside
// the 1.15 schema, or a known field with the wrong wire type): CodecError::UnknownEnumValue.
#include <cstddef>
#include <cstdint>
#include <span>

#include "spacehil/fri/fri_1_15.pb.h"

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
  // Added after the first version (extend only, never reorder):
  UnknownEnumValue,   // a schema field with a value or wire type the 1.15 schema does not have
  TooManyElements,    // more entries or characters than the SDK's fixed buffers hold (§4-5)
};

// The SDK's fixed buffer sizes (nanopb max_count / max_size of 1.15, facts sheet §4.7, §5.2).
inline constexpr int kMaxTransformations = 5;  // requestedTransformations, commandedTransformations
inline constexpr int kMaxIOValues = 10;        // readIORequest, writeIORequest
inline constexpr int kMaxCartesianElements = 6;
inline constexpr int kMaxMatrixElements = 12;  // 3x4, row-major
inline constexpr std::size_t kMaxNameChars = 63;  // plus the NUL in the SDK

const char* to_string(CodecError error);

// Decode one datagram; `message` is overwritten (and keeps its storage for the next call).
CodecError decode(std::span<const std::uint8_t> datagram, FRIMonitoringMessage& message);
CodecError decode(std::span<const std::uint8_t> datagram, FRICommandMessage& message);

// Encode into `out`; returns the byte count, or 0 with `error` set. Checks the same rules as
// decode (identifier, required fields, valid enum values, 7-value vectors, buffer sizes,
// <= 1500 bytes) before writing.
std::size_t encode(const FRIMonitoringMessage& message, std::span<std::uint8_t> out,
                   CodecError& error);
std::size_t encode(const FRICommandMessage& message, std::span<std::uint8_t> out,
                   CodecError& error);

// Helpers for the 7-slot joint vectors.
void set_joint_values(JointValues& values, const double* q7);
void get_joint_values(const JointValues& values, double* q7);

}  // namespace spacehil::fri
