#include "spacehil/fri/fri_codec.hpp"

#include <google/protobuf/unknown_field_set.h>

namespace spacehil::fri {
namespace {

using google::protobuf::Message;

bool joints_ok(bool present, const JointValues& v) { return !present || v.value_size() == kJoints; }

// ---- Unknown fields that carry a schema field number (see the header): an enum value outside
// the schema, or a known field with the wrong wire type. Only messages that hold unknown fields
// are looked at (a has-bit test each), so the common case costs a few loads.

bool schema_field_in_unknowns(const Message& m) {
  const auto& unknown = m.GetReflection()->GetUnknownFields(m);
  if (unknown.empty()) return false;
  const auto* descriptor = m.GetDescriptor();
  for (int i = 0; i < unknown.field_count(); ++i)
    if (descriptor->FindFieldByNumber(unknown.field(i).number()) != nullptr) return true;
  return false;
}

bool bad(const JointValues& v) { return schema_field_in_unknowns(v); }
bool bad(const TimeStamp& t) { return schema_field_in_unknowns(t); }
bool bad(const FriIOValue& io) { return schema_field_in_unknowns(io); }
bool bad(const Transformation& t) {
  return schema_field_in_unknowns(t) || (t.has_timestamp() && bad(t.timestamp()));
}
bool bad(const MessageEndOf& e) {
  return schema_field_in_unknowns(e) || (e.has_messagechecksum() && schema_field_in_unknowns(e.messagechecksum()));
}
template <class Repeated>
bool any_bad(const Repeated& items) {
  for (const auto& item : items)
    if (bad(item)) return true;
  return false;
}

bool has_unknown_schema_values(const FRIMonitoringMessage& m) {
  if (schema_field_in_unknowns(m) || schema_field_in_unknowns(m.header())) return true;
  if (m.has_robotinfo() && schema_field_in_unknowns(m.robotinfo())) return true;
  if (m.has_monitordata()) {
    const auto& d = m.monitordata();
    if (schema_field_in_unknowns(d) || bad(d.measuredjointposition()) || bad(d.measuredtorque()) ||
        bad(d.commandedjointposition()) || bad(d.commandedtorque()) || bad(d.externaltorque()) ||
        any_bad(d.readiorequest()) || (d.has_timestamp() && bad(d.timestamp())))
      return true;
  }
  if (m.has_connectioninfo() && schema_field_in_unknowns(m.connectioninfo())) return true;
  if (m.has_ipodata() && (schema_field_in_unknowns(m.ipodata()) || bad(m.ipodata().jointposition())))
    return true;
  if (any_bad(m.requestedtransformations())) return true;
  return m.has_endofmessagedata() && bad(m.endofmessagedata());
}

bool has_unknown_schema_values(const FRICommandMessage& m) {
  if (schema_field_in_unknowns(m) || schema_field_in_unknowns(m.header())) return true;
  if (m.has_commanddata()) {
    const auto& c = m.commanddata();
    if (schema_field_in_unknowns(c) || bad(c.jointposition()) || bad(c.jointtorque()) ||
        schema_field_in_unknowns(c.cartesianwrenchfeedforward()) ||
        any_bad(c.commandedtransformations()) || any_bad(c.writeiorequest()))
      return true;
  }
  return m.has_endofmessagedata() && bad(m.endofmessagedata());
}

// ---- Enum values set through the C++ API: proto2 setters do not check them in release builds,
// and the wire would carry a value the SDK does not know. Decoded messages always pass.

bool enums_ok(const FriIOValue& io) {
  return FriIOType_IsValid(io.type()) && FriIODirection_IsValid(io.direction());
}
template <class Repeated>
bool all_enums_ok(const Repeated& items) {
  for (const auto& item : items)
    if (!enums_ok(item)) return false;
  return true;
}

bool enums_ok(const FRIMonitoringMessage& m) {
  if (m.has_robotinfo()) {
    const auto& r = m.robotinfo();
    if (!SafetyState_IsValid(r.safetystate()) || !OperationMode_IsValid(r.operationmode()) ||
        !ControlMode_IsValid(r.controlmode()))
      return false;
    for (int i = 0; i < r.drivestate_size(); ++i)
      if (!DriveState_IsValid(r.drivestate(i))) return false;
  }
  if (m.has_connectioninfo() && (!FRISessionState_IsValid(m.connectioninfo().sessionstate()) ||
                                 !FRIConnectionQuality_IsValid(m.connectioninfo().quality())))
    return false;
  if (m.has_ipodata() && (!ClientCommandMode_IsValid(m.ipodata().clientcommandmode()) ||
                          !OverlayType_IsValid(m.ipodata().overlaytype())))
    return false;
  return !m.has_monitordata() || all_enums_ok(m.monitordata().readiorequest());
}

bool enums_ok(const FRICommandMessage& m) {
  return !m.has_commanddata() || all_enums_ok(m.commanddata().writeiorequest());
}

// ---- The SDK's fixed buffers (nanopb max_count / max_size): more entries fail its decoder.

bool name_ok(const std::string& name) { return name.size() <= kMaxNameChars; }
bool sizes_ok(const Transformation& t) {
  return name_ok(t.name()) && t.matrix_size() <= kMaxMatrixElements;
}
CodecError check(const FRIMonitoringMessage& m) {
  if (m.header().messageidentifier() != kMonitoringMessageId) return CodecError::WrongIdentifier;
  if (m.has_robotinfo() && m.robotinfo().drivestate_size() != 0 &&
      m.robotinfo().drivestate_size() != kJoints)
    return CodecError::WrongVectorLength;
  if (m.has_monitordata()) {
    const auto& d = m.monitordata();
    if (!joints_ok(d.has_measuredjointposition(), d.measuredjointposition()) ||
        !joints_ok(d.has_measuredtorque(), d.measuredtorque()) ||
        !joints_ok(d.has_commandedjointposition(), d.commandedjointposition()) ||
        !joints_ok(d.has_commandedtorque(), d.commandedtorque()) ||
        !joints_ok(d.has_externaltorque(), d.externaltorque()))
      return CodecError::WrongVectorLength;
    if (d.readiorequest_size() > kMaxIOValues) return CodecError::TooManyElements;
    for (const auto& io : d.readiorequest())
      if (!name_ok(io.name())) return CodecError::TooManyElements;
  }
  if (m.has_ipodata() && !joints_ok(m.ipodata().has_jointposition(), m.ipodata().jointposition()))
    return CodecError::WrongVectorLength;
  if (m.requestedtransformations_size() > kMaxTransformations) return CodecError::TooManyElements;
  for (const auto& t : m.requestedtransformations())
    if (!sizes_ok(t)) return CodecError::TooManyElements;
  return CodecError::None;
}

CodecError check(const FRICommandMessage& m) {
  if (m.header().messageidentifier() != kCommandMessageId) return CodecError::WrongIdentifier;
  if (m.has_commanddata()) {
    const auto& c = m.commanddata();
    if (!joints_ok(c.has_jointposition(), c.jointposition()) ||
        !joints_ok(c.has_jointtorque(), c.jointtorque()))
      return CodecError::WrongVectorLength;
    if (c.has_cartesianwrenchfeedforward() &&
        c.cartesianwrenchfeedforward().element_size() > kMaxCartesianElements)
      return CodecError::TooManyElements;
    if (c.commandedtransformations_size() > kMaxTransformations ||
        c.writeiorequest_size() > kMaxIOValues)
      return CodecError::TooManyElements;
    for (const auto& t : c.commandedtransformations())
      if (!sizes_ok(t)) return CodecError::TooManyElements;
    for (const auto& io : c.writeiorequest())
      if (!name_ok(io.name())) return CodecError::TooManyElements;
  }
  return CodecError::None;
}

constexpr std::uint32_t expected_identifier(const FRIMonitoringMessage&) { return kMonitoringMessageId; }
constexpr std::uint32_t expected_identifier(const FRICommandMessage&) { return kCommandMessageId; }

template <class Message>
CodecError decode_any(std::span<const std::uint8_t> datagram, Message& message) {
  if (datagram.empty()) return CodecError::Empty;
  if (datagram.size() > kMaxDatagramBytes) return CodecError::Oversize;
  // ParsePartialFromArray clears first and keeps the storage. Not ParseFromArray: on a
  // missing required field that one logs to stderr and builds the field list on the heap.
  if (!message.ParsePartialFromArray(datagram.data(), static_cast<int>(datagram.size())))
    return CodecError::Malformed;
  // The identifier first (the SDK's own test, §3): a message of the other direction parses
  // into nonsense fields and would otherwise be reported as such.
  if (message.has_header() && message.header().has_messageidentifier() &&
      message.header().messageidentifier() != expected_identifier(message))
    return CodecError::WrongIdentifier;
  // Before the required-field test: an out-of-range sessionState would otherwise read as a
  // missing one.
  if (has_unknown_schema_values(message)) return CodecError::UnknownEnumValue;
  if (!message.IsInitialized()) return CodecError::Malformed;
  return check(message);
}

template <class Message>
std::size_t encode_any(const Message& message, std::span<std::uint8_t> out, CodecError& error) {
  if (!message.IsInitialized()) {
    error = CodecError::Malformed;
    return 0;
  }
  if (!enums_ok(message)) {
    error = CodecError::UnknownEnumValue;
    return 0;
  }
  error = check(message);
  if (error != CodecError::None) return 0;
  const std::size_t size = message.ByteSizeLong();
  if (size > kMaxDatagramBytes) {
    error = CodecError::Oversize;
    return 0;
  }
  if (size > out.size()) {
    error = CodecError::BufferTooSmall;
    return 0;
  }
  // Generated serializers write known fields in ascending field number, like the SDK's nanopb
  // encoder (§2), so the same content gives the same bytes.
  message.SerializeWithCachedSizesToArray(out.data());
  return size;
}

}  // namespace

const char* to_string(CodecError error) {
  switch (error) {
    case CodecError::None: return "ok";
    case CodecError::Empty: return "empty datagram";
    case CodecError::Oversize: return "message longer than 1500 bytes";
    case CodecError::Malformed: return "not a valid FRI 1.15 message (or a required field missing)";
    case CodecError::WrongIdentifier: return "wrong message identifier";
    case CodecError::WrongVectorLength: return "joint vector without exactly 7 values";
    case CodecError::BufferTooSmall: return "output buffer too small";
    case CodecError::UnknownEnumValue:
      return "a field with a value or wire type outside the FRI 1.15 schema (e.g. an unknown enum value)";
    case CodecError::TooManyElements:
      return "more entries or characters than the FRI SDK's buffers hold";
  }
  return "unknown codec error";
}

CodecError decode(std::span<const std::uint8_t> d, FRIMonitoringMessage& m) { return decode_any(d, m); }
CodecError decode(std::span<const std::uint8_t> d, FRICommandMessage& m) { return decode_any(d, m); }
std::size_t encode(const FRIMonitoringMessage& m, std::span<std::uint8_t> o, CodecError& e) {
  return encode_any(m, o, e);
}
std::size_t encode(const FRICommandMessage& m, std::span<std::uint8_t> o, CodecError& e) {
  return encode_any(m, o, e);
}

void set_joint_values(JointValues& values, const double* q7) {
  auto* field = values.mutable_value();
  field->Resize(kJoints, 0.0);  // keeps capacity: no allocation once warmed up
  for (int i = 0; i < kJoints; ++i) field->Set(i, q7[i]);
}

void get_joint_values(const JointValues& values, double* q7) {
  for (int i = 0; i < kJoints; ++i) q7[i] = i < values.value_size() ? values.value(i) : 0.0;
}

}  // namespace spacehil::fri
