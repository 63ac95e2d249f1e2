// FRI 1.15 codec against the facts sheet (shared/reference/kuka_fri_protocol.md). Expected
// bytes are written out by hand from the sheet (section 12's worked example, the encoding rules
// of section 2) or with the tiny wire writer below, which knows nothing of protobuf: never
// from our own encoder's earlier output.
#include <gtest/gtest.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/message_differencer.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "spacehil/fri/fri_codec.hpp"
#include "support/allocation_counter.hpp"
#include "support/fri_samples.hpp"

namespace spacehil::fri {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Protobuf wire format by hand (key = field << 3 | wire type; varints 7 bits a byte, low first).
struct Wire {
  Bytes b;
  Wire& raw(std::initializer_list<std::uint8_t> bytes) {
    b.insert(b.end(), bytes);
    return *this;
  }
  Wire& varint(std::uint64_t v) {
    while (v >= 0x80) {
      b.push_back(static_cast<std::uint8_t>((v & 0x7f) | 0x80));
      v >>= 7;
    }
    b.push_back(static_cast<std::uint8_t>(v));
    return *this;
  }
  Wire& key(int field, int wire_type) { return varint(static_cast<std::uint64_t>(field << 3 | wire_type)); }
  Wire& uint(int field, std::uint64_t v) { return key(field, 0).varint(v); }
  Wire& fixed64_raw(double x) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, 8);
    for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
    return *this;
  }
  Wire& dbl(int field, double x) { return key(field, 1).fixed64_raw(x); }
  Wire& bytes(int field, const Bytes& inner) {
    key(field, 2).varint(inner.size());
    b.insert(b.end(), inner.begin(), inner.end());
    return *this;
  }
  Wire& msg(int field, const Wire& inner) { return bytes(field, inner.b); }
  Wire& str(int field, const std::string& s) { return bytes(field, Bytes(s.begin(), s.end())); }
  Wire& doubles_unpacked(int field, const std::vector<double>& v) {
    for (double x : v) dbl(field, x);
    return *this;
  }
  Wire& doubles_packed(int field, const std::vector<double>& v) {
    Wire inner;
    for (double x : v) inner.fixed64_raw(x);
    return bytes(field, inner.b);
  }
};

Wire joint_values(const std::vector<double>& v) { return Wire().doubles_unpacked(1, v); }
Wire monitoring_header(std::uint32_t seq, std::uint32_t reflected = 0) {
  return Wire().uint(1, kMonitoringMessageId).uint(2, seq).uint(3, reflected);
}
Wire connection(int state, int quality) { return Wire().uint(1, state).uint(2, quality); }

const std::vector<double> kQ{0.0, 0.5, 0.0, -1.0, 0.0, 0.5, 0.0};  // the sheet's §12 values
const std::vector<double> kSeven{0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7};

// ---- The sheet's worked example (section 12), byte by byte.

// 0.0, 0.5 and -1.0 as IEEE-754 little-endian doubles, written out.
#define D0 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00
#define DHALF 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xe0, 0x3f
#define DM1 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0xbf
#define SEVEN_VALUES 0x09, D0, 0x09, DHALF, 0x09, D0, 0x09, DM1, 0x09, D0, 0x09, DHALF, 0x09, D0

const Bytes kExampleMonitoring{
    0x0a, 0x09, 0x08, 0xc2, 0xa2, 0x91, 0x01, 0x10, 0x01, 0x18, 0x00,  // header
    0x1a, 0x41, 0x1a, 0x3f, SEVEN_VALUES,                              // monitorData.commandedJointPosition
    0x22, 0x08, 0x08, 0x01, 0x10, 0x02, 0x18, 0x01, 0x20, 0x01,        // connectionInfo
};
const Bytes kExampleCommand{
    0x0a, 0x08, 0x08, 0x81, 0x80, 0x0d, 0x10, 0x00, 0x18, 0x01,  // header
    0x12, 0x41, 0x0a, 0x3f, SEVEN_VALUES,                        // commandData.jointPosition
};

FRIMonitoringMessage example_monitoring() { return test::fri_example_monitoring(); }
FRICommandMessage example_command() { return test::fri_example_command(); }

template <class M>
Bytes encoded(const M& m) {
  Bytes out(kMaxDatagramBytes);
  CodecError e = CodecError::None;
  const std::size_t n = encode(m, out, e);
  EXPECT_EQ(e, CodecError::None) << to_string(e);
  out.resize(n);
  return out;
}

// The error of an encode that must fail (and write nothing).
template <class M>
CodecError encode_error(const M& m, std::size_t buffer = kMaxDatagramBytes) {
  Bytes out(buffer);
  CodecError e = CodecError::None;
  EXPECT_EQ(encode(m, out, e), 0u);
  return e;
}

template <class M>
CodecError decoded(const Bytes& bytes, M& m) {
  return decode(std::span<const std::uint8_t>(bytes.data(), bytes.size()), m);
}

std::vector<double> values(const JointValues& v) {
  std::vector<double> q(7);
  get_joint_values(v, q.data());
  return q;
}

TEST(FriCodec, WorkedExampleMonitoringIsByteExact) {
  ASSERT_EQ(kExampleMonitoring.size(), 88u);
  EXPECT_EQ(encoded(example_monitoring()), kExampleMonitoring);
  FRIMonitoringMessage m;
  ASSERT_EQ(decoded(kExampleMonitoring, m), CodecError::None);
  EXPECT_EQ(m.header().sequencecounter(), 1u);
  EXPECT_EQ(m.header().reflectedsequencecounter(), 0u);
  EXPECT_EQ(values(m.monitordata().commandedjointposition()), kQ);
  EXPECT_EQ(m.connectioninfo().sessionstate(), MONITORING_WAIT);
  EXPECT_EQ(m.connectioninfo().quality(), GOOD);
  EXPECT_EQ(m.connectioninfo().sendperiod(), 1u);
  EXPECT_EQ(m.connectioninfo().receivemultiplier(), 1u);
  EXPECT_FALSE(m.has_robotinfo());
  EXPECT_FALSE(m.has_ipodata());
}

TEST(FriCodec, WorkedExampleCommandIsByteExact) {
  ASSERT_EQ(kExampleCommand.size(), 77u);
  EXPECT_EQ(encoded(example_command()), kExampleCommand);
  FRICommandMessage m;
  ASSERT_EQ(decoded(kExampleCommand, m), CodecError::None);
  EXPECT_EQ(m.header().messageidentifier(), kCommandMessageId);
  EXPECT_EQ(m.header().sequencecounter(), 0u);
  EXPECT_EQ(m.header().reflectedsequencecounter(), 1u);
  EXPECT_EQ(values(m.commanddata().jointposition()), kQ);
}

TEST(FriCodec, HeaderOnlyCommandIsTenBytes) {
  FRICommandMessage m = example_command();
  m.clear_commanddata();
  EXPECT_EQ(encoded(m), (Bytes{0x0a, 0x08, 0x08, 0x81, 0x80, 0x0d, 0x10, 0x00, 0x18, 0x01}));
}

TEST(FriCodec, RequiredZerosAndLargeCountersAreEncoded) {
  // Required fields go out even when 0 (§2); counters are uint32 varints that wrap (§8).
  FRICommandMessage m = example_command();
  m.clear_commanddata();
  m.mutable_header()->set_sequencecounter(0xffffffffu);
  m.mutable_header()->set_reflectedsequencecounter(0);
  EXPECT_EQ(encoded(m), (Bytes{0x0a, 0x0c, 0x08, 0x81, 0x80, 0x0d, 0x10, 0xff, 0xff, 0xff, 0xff,
                               0x0f, 0x18, 0x00}));
}

TEST(FriCodec, NegativeInt32IsATenByteVarint) {
  FRIMonitoringMessage m = example_monitoring();
  m.clear_monitordata();
  m.clear_connectioninfo();
  m.mutable_robotinfo()->set_numberofjoints(-1);
  const Bytes expected = Wire()
                             .msg(1, monitoring_header(1))
                             .raw({0x12, 0x0b, 0x08, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
                                   0xff, 0xff, 0x01})
                             .b;
  EXPECT_EQ(encoded(m), expected);
}

// ---- Arrays: JointValues unpacked on encode, both forms on decode; fixed arrays packed.

TEST(FriCodec, PackedJointValuesAreAcceptedOnDecode) {
  const Bytes packed = Wire()
                           .msg(1, monitoring_header(5))
                           .msg(3, Wire().msg(1, Wire().doubles_packed(1, kSeven)))
                           .msg(4, connection(2, 3))
                           .msg(5, Wire().msg(1, Wire().doubles_packed(1, kQ)))
                           .b;
  // header (11 bytes), monitorData key and length, its field 1's key and length, then the
  // JointValues: key 0x0a (field 1, wire type 2 = packed) and 56 bytes.
  ASSERT_EQ(packed[15], 0x0a);
  ASSERT_EQ(packed[16], 56);
  FRIMonitoringMessage m;
  ASSERT_EQ(decoded(packed, m), CodecError::None);
  EXPECT_EQ(values(m.monitordata().measuredjointposition()), kSeven);
  EXPECT_EQ(values(m.ipodata().jointposition()), kQ);
  // A command with a packed jointPosition (the controller side decodes those).
  const Bytes command = Wire()
                            .msg(1, Wire().uint(1, kCommandMessageId).uint(2, 3).uint(3, 4))
                            .msg(2, Wire().msg(1, Wire().doubles_packed(1, kSeven)))
                            .b;
  FRICommandMessage c;
  ASSERT_EQ(decoded(command, c), CodecError::None);
  EXPECT_EQ(values(c.commanddata().jointposition()), kSeven);
}

TEST(FriCodec, JointTorquesAreUnpackedAndWrenchIsPacked) {
  FRICommandMessage m = example_command();
  m.mutable_header()->set_reflectedsequencecounter(7);
  set_joint_values(*m.mutable_commanddata()->mutable_jointtorque(), kSeven.data());
  const std::vector<double> wrench{1.0, -2.0, 3.0, 0.25, -0.5, 0.75};
  for (double w : wrench) m.mutable_commanddata()->mutable_cartesianwrenchfeedforward()->add_element(w);
  const Bytes expected =
      Wire()
          .msg(1, Wire().uint(1, kCommandMessageId).uint(2, 0).uint(3, 7))
          .msg(2, Wire()
                      .msg(1, joint_values(kQ))
                      .msg(2, Wire().doubles_packed(1, wrench))  // 0x0a, 48, raw doubles
                      .msg(3, joint_values(kSeven)))
          .b;
  EXPECT_EQ(encoded(m), expected);
  // The wrench sub-message by hand: key 0x12, length 50, then 0x0a 0x30 and 48 bytes.
  const Bytes e = encoded(m);
  const std::size_t at = 10 + 3 + 65;  // header, commandData key + 2-byte length, jointPosition
  ASSERT_GT(e.size(), at + 4);
  EXPECT_EQ(e[at], 0x12);
  EXPECT_EQ(e[at + 1], 50);
  EXPECT_EQ(e[at + 2], 0x0a);
  EXPECT_EQ(e[at + 3], 48);
}

TEST(FriCodec, TransformationMatrixIsPacked) {
  FRICommandMessage m = example_command();
  m.clear_commanddata();
  auto* t = m.mutable_commanddata()->add_commandedtransformations();
  t->set_name("Tool");
  std::vector<double> matrix;
  for (int i = 0; i < 12; ++i) matrix.push_back(0.125 * i - 0.5);
  for (double x : matrix) t->add_matrix(x);
  t->mutable_timestamp()->set_sec(100);
  t->mutable_timestamp()->set_nanosec(2000);
  const Bytes expected =
      Wire()
          .msg(1, Wire().uint(1, kCommandMessageId).uint(2, 0).uint(3, 1))
          .msg(2, Wire().msg(4, Wire()
                                    .str(1, "Tool")
                                    .doubles_packed(2, matrix)
                                    .msg(3, Wire().uint(1, 100).uint(2, 2000))))
          .b;
  EXPECT_EQ(encoded(m), expected);
  // Unpacked matrices decode too (protobuf accepts both forms of a repeated scalar).
  const Bytes unpacked =
      Wire()
          .msg(1, Wire().uint(1, kCommandMessageId).uint(2, 0).uint(3, 1))
          .msg(2, Wire().msg(4, Wire().str(1, "Tool").doubles_unpacked(2, matrix)))
          .b;
  FRICommandMessage c;
  ASSERT_EQ(decoded(unpacked, c), CodecError::None);
  ASSERT_EQ(c.commanddata().commandedtransformations(0).matrix_size(), 12);
  EXPECT_EQ(c.commanddata().commandedtransformations(0).matrix(11), matrix[11]);
}

TEST(FriCodec, DriveStatePackedAndUnpackedAreAccepted) {
  Wire unpacked_info, packed_list;
  for (int i = 0; i < 7; ++i) unpacked_info.uint(5, i == 3 ? 1 : 2);  // 0x28 vv per joint
  for (int i = 0; i < 7; ++i) packed_list.varint(i == 3 ? 1 : 2);
  const Wire packed_info = Wire().bytes(5, packed_list.b);  // 0x2a 07 vv...
  for (const Wire* info : std::initializer_list<const Wire*>{&unpacked_info, &packed_info}) {
    const Bytes bytes =
        Wire().msg(1, monitoring_header(2)).msg(2, *info).msg(4, connection(1, 2)).b;
    FRIMonitoringMessage m;
    ASSERT_EQ(decoded(bytes, m), CodecError::None);
    ASSERT_EQ(m.robotinfo().drivestate_size(), 7);
    for (int i = 0; i < 7; ++i) EXPECT_EQ(m.robotinfo().drivestate(i), i == 3 ? TRANSITIONING : ACTIVE);
  }
  EXPECT_EQ(packed_info.b[0], 0x2a);
  EXPECT_EQ(unpacked_info.b[0], 0x28);
}

// ---- Round trips with every field of the schema set.

// Asserts that every field of every (sub)message of `m` is present (set or non-empty), so that
// the round trips below cover the whole schema, and fail if a field is added but not set.
void expect_every_field_set(const google::protobuf::Message& m, const std::string& path) {
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    const std::string p = path + "." + f->name();
    if (f->is_repeated()) {
      ASSERT_GT(r->FieldSize(m, f), 0) << p << " is not set";
      if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE)
        for (int k = 0; k < r->FieldSize(m, f); ++k)
          expect_every_field_set(r->GetRepeatedMessage(m, f, k), p + "[" + std::to_string(k) + "]");
    } else {
      ASSERT_TRUE(r->HasField(m, f)) << p << " is not set";
      if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE)
        expect_every_field_set(r->GetMessage(m, f), p);
    }
  }
}

const auto full_monitoring = test::fri_full_monitoring;
const auto full_command = test::fri_full_command;
const auto fill_io = test::fri_fill_io;
const auto fill_transformation = test::fri_fill_transformation;

TEST(FriCodec, MonitoringRoundTripWithEveryField) {
  const FRIMonitoringMessage m = full_monitoring(true);
  expect_every_field_set(m, "FRIMonitoringMessage");
  FRIMonitoringMessage back;
  ASSERT_EQ(decoded(encoded(m), back), CodecError::None);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(m, back)) << back.DebugString();
  EXPECT_EQ(back.robotinfo().safetystate(), SAFETY_STOP_LEVEL_2);
  EXPECT_EQ(back.monitordata().readiorequest(1).name(), "Ethercat_X3.Analog1");
  EXPECT_EQ(back.ipodata().trackingperformance(), 0.9375);
}

TEST(FriCodec, CommandRoundTripWithEveryField) {
  const FRICommandMessage m = full_command(true);
  expect_every_field_set(m, "FRICommandMessage");
  FRICommandMessage back;
  ASSERT_EQ(decoded(encoded(m), back), CodecError::None);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(m, back)) << back.DebugString();
  EXPECT_EQ(back.header().sequencecounter(), 4000000000u);
}

TEST(FriCodec, DecodingDoesNotDependOnFieldOrder) {
  // The sheet's monitoring example with its three top-level fields reversed.
  const Bytes header(kExampleMonitoring.begin(), kExampleMonitoring.begin() + 11);
  const Bytes data(kExampleMonitoring.begin() + 11, kExampleMonitoring.begin() + 78);
  const Bytes conn(kExampleMonitoring.begin() + 78, kExampleMonitoring.end());
  Bytes reversed = conn;
  reversed.insert(reversed.end(), data.begin(), data.end());
  reversed.insert(reversed.end(), header.begin(), header.end());
  FRIMonitoringMessage m;
  ASSERT_EQ(decoded(reversed, m), CodecError::None);
  EXPECT_EQ(values(m.monitordata().commandedjointposition()), kQ);
  EXPECT_EQ(encoded(m), kExampleMonitoring);  // and re-encodes in field order
}

TEST(FriCodec, UnknownFieldsAreSkipped) {
  // Forward compatibility (§2): fields 7 and 14 are not in the 1.15 schema.
  Bytes bytes = kExampleMonitoring;
  const Bytes extra = Wire().uint(7, 42).str(14, "future").dbl(9, 1.5).b;
  bytes.insert(bytes.end(), extra.begin(), extra.end());
  FRIMonitoringMessage m;
  ASSERT_EQ(decoded(bytes, m), CodecError::None);
  EXPECT_EQ(m.connectioninfo().sessionstate(), MONITORING_WAIT);
}

// ---- Sizes observed on the wire (§1).

TEST(FriCodec, ObservedSizes) {
  const std::size_t monitoring = encoded(full_monitoring(false)).size();
  EXPECT_GE(monitoring, 390u);
  EXPECT_LE(monitoring, 470u);
  FRICommandMessage c = example_command();
  EXPECT_EQ(encoded(c).size(), 77u);
  c.mutable_header()->set_sequencecounter(300);  // 2-byte counters: the sheet's 79
  c.mutable_header()->set_reflectedsequencecounter(300);
  EXPECT_EQ(encoded(c).size(), 79u);
  set_joint_values(*c.mutable_commanddata()->mutable_jointtorque(), kSeven.data());
  EXPECT_EQ(encoded(c).size(), 145u);  // positions + torques: 143-145
  c.mutable_commanddata()->clear_jointtorque();
  for (int i = 0; i < 6; ++i) c.mutable_commanddata()->mutable_cartesianwrenchfeedforward()->add_element(1.0);
  EXPECT_EQ(encoded(c).size(), 131u);  // positions + wrench: 129-131
  c.clear_commanddata();
  c.mutable_header()->set_sequencecounter(0);
  c.mutable_header()->set_reflectedsequencecounter(1);
  EXPECT_EQ(encoded(c).size(), 10u);
}

// ---- Rejections.

TEST(FriCodecRejects, WrongIdentifiers) {
  FRIMonitoringMessage m;
  FRICommandMessage c;
  // A command offered to the monitoring decoder and the other way round.
  EXPECT_EQ(decoded(kExampleCommand, m), CodecError::WrongIdentifier);
  EXPECT_EQ(decoded(kExampleMonitoring, c), CodecError::WrongIdentifier);
  Bytes other = kExampleMonitoring;
  other[6] = 0x02;  // 0x245142 -> 0x045142
  EXPECT_EQ(decoded(other, m), CodecError::WrongIdentifier);
  FRIMonitoringMessage wrong = example_monitoring();
  wrong.mutable_header()->set_messageidentifier(kCommandMessageId);
  EXPECT_EQ(encode_error(wrong), CodecError::WrongIdentifier);
}

TEST(FriCodecRejects, EmptyAndTruncatedDatagrams) {
  FRIMonitoringMessage m;
  EXPECT_EQ(decode(std::span<const std::uint8_t>(), m), CodecError::Empty);
  // Every cut of the worked example: protobuf has no framing, so a cut exactly between two
  // top-level fields is a shorter valid message (header only at 11, header + monitorData at 78);
  // every other cut lies inside a field and must be rejected.
  for (std::size_t n = 1; n < kExampleMonitoring.size(); ++n) {
    const Bytes cut(kExampleMonitoring.begin(), kExampleMonitoring.begin() + static_cast<long>(n));
    const CodecError e = decoded(cut, m);
    if (n == 11 || n == 78)
      EXPECT_EQ(e, CodecError::None) << n;
    else
      EXPECT_NE(e, CodecError::None) << "cut at " << n;
  }
  FRICommandMessage c;
  for (std::size_t n = 1; n < kExampleCommand.size(); ++n) {
    const Bytes cut(kExampleCommand.begin(), kExampleCommand.begin() + static_cast<long>(n));
    if (n != 10) EXPECT_NE(decoded(cut, c), CodecError::None) << "cut at " << n;
  }
}

TEST(FriCodecRejects, OversizeDatagrams) {
  // The worked example padded with an unknown field to exactly 1500 and to 1501 bytes.
  for (std::size_t total : {std::size_t{1500}, std::size_t{1501}, std::size_t{4000}}) {
    Bytes bytes = kExampleMonitoring;
    const std::size_t pad = total - bytes.size() - 3;  // key + 2-byte length
    bytes.push_back(0x72);                             // field 14, wire type 2
    bytes.push_back(static_cast<std::uint8_t>((pad & 0x7f) | 0x80));
    bytes.push_back(static_cast<std::uint8_t>(pad >> 7));
    bytes.resize(total, 0x55);
    ASSERT_EQ(bytes.size(), total);
    FRIMonitoringMessage m;
    EXPECT_EQ(decoded(bytes, m), total <= 1500 ? CodecError::None : CodecError::Oversize) << total;
  }
  // Encoding: 5 transformations and 10 IOs with 63-character names do not fit in 1500 bytes.
  FRICommandMessage c = full_command(false);
  for (int i = 0; i < kMaxTransformations; ++i)
    fill_transformation(*c.mutable_commanddata()->add_commandedtransformations(), std::string(63, 'a' + i));
  for (int i = 0; i < kMaxIOValues; ++i)
    fill_io(*c.mutable_commanddata()->add_writeiorequest(), std::string(63, 'A' + i), ANALOG);
  ASSERT_GT(c.ByteSizeLong(), 1500u);
  EXPECT_EQ(encode_error(c, 4000), CodecError::Oversize);
  // And a buffer shorter than the message.
  EXPECT_EQ(encode_error(example_command(), 76), CodecError::BufferTooSmall);
}

TEST(FriCodecRejects, MissingRequiredFields) {
  const auto monitoring = [](const Wire& header, const Wire& conn) {
    return Wire().msg(1, header).msg(4, conn).b;
  };
  FRIMonitoringMessage m;
  const Wire ok_header = monitoring_header(1);
  ASSERT_EQ(decoded(monitoring(ok_header, connection(1, 2)), m), CodecError::None);
  // No header at all.
  EXPECT_EQ(decoded(Wire().msg(4, connection(1, 2)).b, m), CodecError::Malformed);
  // Header without reflectedSequenceCounter / sequenceCounter / identifier.
  EXPECT_EQ(decoded(monitoring(Wire().uint(1, kMonitoringMessageId).uint(2, 1), connection(1, 2)), m),
            CodecError::Malformed);
  EXPECT_EQ(decoded(monitoring(Wire().uint(1, kMonitoringMessageId).uint(3, 1), connection(1, 2)), m),
            CodecError::Malformed);
  EXPECT_EQ(decoded(monitoring(Wire().uint(2, 1).uint(3, 1), connection(1, 2)), m), CodecError::Malformed);
  // connectionInfo without quality / sessionState.
  EXPECT_EQ(decoded(monitoring(ok_header, Wire().uint(1, 1)), m), CodecError::Malformed);
  EXPECT_EQ(decoded(monitoring(ok_header, Wire().uint(2, 2)), m), CodecError::Malformed);
  // TimeStamp without nanosec; FriIOValue without type; Transformation without name.
  EXPECT_EQ(decoded(Wire().msg(1, ok_header).msg(3, Wire().msg(15, Wire().uint(1, 5))).b, m),
            CodecError::Malformed);
  EXPECT_EQ(decoded(Wire().msg(1, ok_header).msg(3, Wire().msg(8, Wire().str(1, "A.B").uint(3, 0))).b, m),
            CodecError::Malformed);
  EXPECT_EQ(decoded(Wire().msg(1, ok_header).msg(6, Wire().doubles_packed(2, {1.0})).b, m),
            CodecError::Malformed);
  // Command: header without reflectedSequenceCounter (the SDK's "missing required field").
  FRICommandMessage c;
  EXPECT_EQ(decoded(Wire().msg(1, Wire().uint(1, kCommandMessageId).uint(2, 0)).b, c), CodecError::Malformed);
  EXPECT_EQ(decoded(Wire().msg(2, Wire().msg(1, joint_values(kQ))).b, c), CodecError::Malformed);
  // Encoding refuses them as well.
  FRICommandMessage incomplete = example_command();
  incomplete.mutable_header()->clear_reflectedsequencecounter();
  EXPECT_EQ(encode_error(incomplete), CodecError::Malformed);
}

TEST(FriCodecRejects, WrongVectorLengths) {
  const std::vector<double> six(6, 0.5), eight(8, 0.5);
  FRIMonitoringMessage m;
  // Each JointValues of the monitoring message, with 6 and with 8 values.
  for (int field : {1, 2, 3, 4, 5}) {
    for (const auto* v : {&six, &eight}) {
      const Bytes bytes = Wire()
                              .msg(1, monitoring_header(1))
                              .msg(3, Wire().msg(field, joint_values(*v)))
                              .msg(4, connection(1, 2))
                              .b;
      EXPECT_EQ(decoded(bytes, m), CodecError::WrongVectorLength) << "monitorData field " << field;
    }
  }
  for (const auto* v : {&six, &eight}) {
    const Bytes ipo = Wire().msg(1, monitoring_header(1)).msg(5, Wire().msg(1, joint_values(*v))).b;
    EXPECT_EQ(decoded(ipo, m), CodecError::WrongVectorLength);
    const Bytes packed =
        Wire().msg(1, monitoring_header(1)).msg(5, Wire().msg(1, Wire().doubles_packed(1, *v))).b;
    EXPECT_EQ(decoded(packed, m), CodecError::WrongVectorLength);
  }
  for (int n : {6, 8}) {
    Wire info;
    for (int i = 0; i < n; ++i) info.uint(5, 2);
    EXPECT_EQ(decoded(Wire().msg(1, monitoring_header(1)).msg(2, info).b, m), CodecError::WrongVectorLength);
  }
  FRICommandMessage c;
  for (int field : {1, 3}) {
    for (const auto* v : {&six, &eight}) {
      const Bytes bytes = Wire()
                              .msg(1, Wire().uint(1, kCommandMessageId).uint(2, 0).uint(3, 0))
                              .msg(2, Wire().msg(field, joint_values(*v)))
                              .b;
      EXPECT_EQ(decoded(bytes, c), CodecError::WrongVectorLength) << "commandData field " << field;
    }
  }
  // The encoder refuses what the SDK's 7-slot buffers would misalign.
  FRICommandMessage six_out = example_command();
  six_out.mutable_commanddata()->mutable_jointposition()->mutable_value()->RemoveLast();
  FRIMonitoringMessage eight_out = example_monitoring();
  eight_out.mutable_monitordata()->mutable_commandedjointposition()->add_value(1.0);
  EXPECT_EQ(encode_error(six_out), CodecError::WrongVectorLength);
  EXPECT_EQ(encode_error(eight_out), CodecError::WrongVectorLength);
}

TEST(FriCodecRejects, MoreThanTheSdkBuffersHold) {
  FRICommandMessage c;
  const auto command = [](const Wire& data) {
    return Wire().msg(1, Wire().uint(1, kCommandMessageId).uint(2, 0).uint(3, 0)).msg(2, data).b;
  };
  EXPECT_EQ(decoded(command(Wire().msg(2, Wire().doubles_packed(1, std::vector<double>(6, 1.0)))), c),
            CodecError::None);
  EXPECT_EQ(decoded(command(Wire().msg(2, Wire().doubles_packed(1, std::vector<double>(7, 1.0)))), c),
            CodecError::TooManyElements);
  EXPECT_EQ(decoded(command(Wire().msg(4, Wire().str(1, "T").doubles_packed(2, std::vector<double>(13, 1.0)))), c),
            CodecError::TooManyElements);
  EXPECT_EQ(decoded(command(Wire().msg(4, Wire().str(1, std::string(63, 'x')))), c), CodecError::None);
  EXPECT_EQ(decoded(command(Wire().msg(4, Wire().str(1, std::string(64, 'x')))), c),
            CodecError::TooManyElements);
  Wire six_transformations;
  for (int i = 0; i < 6; ++i) six_transformations.msg(4, Wire().str(1, "T"));
  EXPECT_EQ(decoded(command(six_transformations), c), CodecError::TooManyElements);
  Wire eleven_ios;
  for (int i = 0; i < 11; ++i) eleven_ios.msg(5, Wire().str(1, "A.B").uint(2, 0).uint(3, 1));
  EXPECT_EQ(decoded(command(eleven_ios), c), CodecError::TooManyElements);
  FRIMonitoringMessage m;
  Wire eleven_reads;
  for (int i = 0; i < 11; ++i) eleven_reads.msg(8, Wire().str(1, "A.B").uint(2, 0).uint(3, 0));
  EXPECT_EQ(decoded(Wire().msg(1, monitoring_header(1)).msg(3, eleven_reads).b, m), CodecError::TooManyElements);
  Wire six_requested = Wire().msg(1, monitoring_header(1));
  for (int i = 0; i < 6; ++i) six_requested.msg(6, Wire().str(1, "T"));
  EXPECT_EQ(decoded(six_requested.b, m), CodecError::TooManyElements);
}

TEST(FriCodecRejects, EnumValuesOutsideTheSchema) {
  FRIMonitoringMessage m;
  // sessionState 5 and quality 4 do not exist; protobuf would call them "missing".
  EXPECT_EQ(decoded(Wire().msg(1, monitoring_header(1)).msg(4, connection(5, 2)).b, m),
            CodecError::UnknownEnumValue);
  EXPECT_EQ(decoded(Wire().msg(1, monitoring_header(1)).msg(4, connection(1, 4)).b, m),
            CodecError::UnknownEnumValue);
  // An unknown safetyState must not read as "no safety state" (= normal operation).
  EXPECT_EQ(decoded(Wire().msg(1, monitoring_header(1)).msg(2, Wire().uint(2, 9)).b, m),
            CodecError::UnknownEnumValue);
  Wire drives;
  for (int i = 0; i < 7; ++i) drives.uint(5, i == 6 ? 3 : 2);
  EXPECT_EQ(decoded(Wire().msg(1, monitoring_header(1)).msg(2, drives).b, m), CodecError::UnknownEnumValue);
  EXPECT_EQ(decoded(Wire().msg(1, monitoring_header(1)).msg(5, Wire().uint(10, 7)).b, m),
            CodecError::UnknownEnumValue);
  // A known field with the wrong wire type (safetyState as a double).
  EXPECT_EQ(decoded(Wire().msg(1, monitoring_header(1)).msg(2, Wire().dbl(2, 0.0)).b, m),
            CodecError::UnknownEnumValue);
  // The encoder refuses enum values the setters let through.
  FRIMonitoringMessage out_of_range = example_monitoring();
  out_of_range.mutable_connectioninfo()->set_sessionstate(static_cast<FRISessionState>(9));
  EXPECT_EQ(encode_error(out_of_range), CodecError::UnknownEnumValue);
}

TEST(FriCodecRejects, GarbageAndErrorTexts) {
  FRIMonitoringMessage m;
  EXPECT_EQ(decoded(Bytes{0xff, 0xff, 0xff}, m), CodecError::Malformed);
  EXPECT_EQ(decoded(Bytes{0x0a, 0x7f, 0x08}, m), CodecError::Malformed);  // length past the end
  EXPECT_EQ(decoded(Bytes{0x00}, m), CodecError::Malformed);              // field number 0
  for (CodecError e : {CodecError::None, CodecError::Empty, CodecError::Oversize, CodecError::Malformed,
                       CodecError::WrongIdentifier, CodecError::WrongVectorLength,
                       CodecError::BufferTooSmall, CodecError::UnknownEnumValue,
                       CodecError::TooManyElements})
    EXPECT_STRNE(to_string(e), "unknown codec error");
}

// ---- No heap allocation once warmed up (the client decodes and encodes in its 1 kHz loop).

TEST(FriCodec, WarmedUpDecodeAndEncodeDoNotAllocate) {
  ASSERT_TRUE(test::allocation_counter_works());
  const Bytes monitoring_bytes = encoded(full_monitoring(true));
  const Bytes command_bytes = encoded(full_command(true));
  FRIMonitoringMessage m;
  FRICommandMessage c_in, c_out = full_command(true);
  Bytes out(kMaxDatagramBytes);
  CodecError e = CodecError::None;
  std::size_t total = 0;
  const auto cycle = [&](int k) {
    e = decode(std::span<const std::uint8_t>(monitoring_bytes), m);
    total += e == CodecError::None ? 1 : 0;
    e = decode(std::span<const std::uint8_t>(command_bytes), c_in);
    total += e == CodecError::None ? 1 : 0;
    c_out.mutable_header()->set_sequencecounter(static_cast<std::uint32_t>(k));
    c_out.mutable_header()->set_reflectedsequencecounter(m.header().sequencecounter());
    double q[7];
    get_joint_values(m.ipodata().jointposition(), q);
    set_joint_values(*c_out.mutable_commanddata()->mutable_jointposition(), q);
    total += encode(c_out, out, e);
    total += encode(m, out, e);
  };
  for (int k = 0; k < 3; ++k) cycle(k);
  const long allocations = test::heap_allocations_during([&] {
    for (int k = 0; k < 1000; ++k) cycle(k);
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(total, 1000u);
}

}  // namespace
}  // namespace spacehil::fri
