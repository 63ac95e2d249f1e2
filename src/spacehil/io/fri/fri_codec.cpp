#include "spacehil/io/fri/fri_codec.hpp"

namespace spacehil::fri {
namespace {

bool joints_ok(bool present, const JointValues& v) { return !present || v.value_size() == kJoints; }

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
  }
  if (m.has_ipodata() && !joints_ok(m.ipodata().has_jointposition(), m.ipodata().jointposition()))
    return CodecError::WrongVectorLength;
  return CodecError::None;
}

CodecError check(const FRICommandMessage& m) {
  if (m.header().messageidentifier() != kCommandMessageId) return CodecError::WrongIdentifier;
  if (m.has_commanddata()) {
    const auto& c = m.commanddata();
    if (!joints_ok(c.has_jointposition(), c.jointposition()) ||
        !joints_ok(c.has_jointtorque(), c.jointtorque()))
      return CodecError::WrongVectorLength;
    if (c.has_cartesianwrenchfeedforward() && c.cartesianwrenchfeedforward().element_size() > 6)
      return CodecError::WrongVectorLength;
  }
  return CodecError::None;
}

template <class Message>
CodecError decode_any(std::span<const std::uint8_t> datagram, Message& message) {
  if (datagram.empty()) return CodecError::Empty;
  if (datagram.size() > kMaxDatagramBytes) return CodecError::Oversize;
  // ParseFromArray clears first and fails on a missing required field.
  if (!message.ParseFromArray(datagram.data(), static_cast<int>(datagram.size())))
    return CodecError::Malformed;
  return check(message);
}

template <class Message>
std::size_t encode_any(const Message& message, std::span<std::uint8_t> out, CodecError& error) {
  if (!message.IsInitialized()) {
    error = CodecError::Malformed;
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
  // Serialization writes fields in ascending field number, like the SDK's nanopb encoder.
  message.SerializeWithCachedSizesToArray(out.data());
  return size;
}

}  // namespace

const char* to_string(CodecError error) {
  switch (error) {
    case CodecError::None: return "ok";
    case CodecError::Empty: return "empty datagram";
    case CodecError::Oversize: return "datagram longer than 1500 bytes";
    case CodecError::Malformed: return "not a valid FRI 1.15 message (or a required field missing)";
    case CodecError::WrongIdentifier: return "wrong message identifier";
    case CodecError::WrongVectorLength: return "joint vector without exactly 7 values";
    case CodecError::BufferTooSmall: return "output buffer too small";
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
