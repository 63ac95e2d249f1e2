#include "support/fri_samples.hpp"

#include <array>

namespace spacehil::test {

using namespace fri;

namespace {
constexpr std::array<double, 7> kQ{0.0, 0.5, 0.0, -1.0, 0.0, 0.5, 0.0};
constexpr std::array<double, 7> kSeven{0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7};

void fill_end(MessageEndOf& e) {
  e.set_messagelength(-5);
  e.mutable_messagechecksum()->set_crc32(-123456);
}
}  // namespace

FRIMonitoringMessage fri_example_monitoring() {
  FRIMonitoringMessage m;
  m.mutable_header()->set_messageidentifier(kMonitoringMessageId);
  m.mutable_header()->set_sequencecounter(1);
  m.mutable_header()->set_reflectedsequencecounter(0);
  set_joint_values(*m.mutable_monitordata()->mutable_commandedjointposition(), kQ.data());
  auto* c = m.mutable_connectioninfo();
  c->set_sessionstate(MONITORING_WAIT);
  c->set_quality(GOOD);
  c->set_sendperiod(1);
  c->set_receivemultiplier(1);
  return m;
}

FRICommandMessage fri_example_command() {
  FRICommandMessage m;
  m.mutable_header()->set_messageidentifier(kCommandMessageId);
  m.mutable_header()->set_sequencecounter(0);
  m.mutable_header()->set_reflectedsequencecounter(1);
  set_joint_values(*m.mutable_commanddata()->mutable_jointposition(), kQ.data());
  return m;
}

void fri_fill_io(FriIOValue& io, const std::string& name, FriIOType type) {
  io.set_name(name);
  io.set_type(type);
  io.set_direction(OUTPUT);
  // Both value fields, so that the schema is covered (the IO rules of §6 are the client's).
  io.set_digitalvalue(0x123456789abcull);
  io.set_analogvalue(0.75);
}

void fri_fill_transformation(Transformation& t, const std::string& name) {
  t.set_name(name);
  for (int i = 0; i < 12; ++i) t.add_matrix(i * 0.1 - 0.3);
  t.mutable_timestamp()->set_sec(1700000000u);
  t.mutable_timestamp()->set_nanosec(999999999u);
}

FRIMonitoringMessage fri_full_monitoring(bool everything) {
  FRIMonitoringMessage m;
  auto* h = m.mutable_header();
  h->set_messageidentifier(kMonitoringMessageId);
  h->set_sequencecounter(400);  // a run of a few hundred messages, as on the sheet's wire
  h->set_reflectedsequencecounter(399);
  auto* r = m.mutable_robotinfo();
  r->set_numberofjoints(7);
  r->set_safetystate(SAFETY_STOP_LEVEL_2);
  for (int i = 0; i < 7; ++i) r->add_drivestate(ACTIVE);
  r->set_operationmode(AUTOMATIC_MODE);
  r->set_controlmode(JOINT_IMPEDANCE_CONTROLMODE);
  auto* d = m.mutable_monitordata();
  std::array<double, 7> q = kSeven;
  set_joint_values(*d->mutable_measuredjointposition(), q.data());
  for (double& x : q) x *= 10.0;
  set_joint_values(*d->mutable_measuredtorque(), q.data());
  set_joint_values(*d->mutable_commandedjointposition(), kQ.data());
  for (double& x : q) x *= -1.5;
  set_joint_values(*d->mutable_commandedtorque(), q.data());
  for (double& x : q) x *= 0.01;
  set_joint_values(*d->mutable_externaltorque(), q.data());
  d->mutable_timestamp()->set_sec(1700000123u);
  d->mutable_timestamp()->set_nanosec(456789012u);
  auto* c = m.mutable_connectioninfo();
  c->set_sessionstate(COMMANDING_ACTIVE);
  c->set_quality(EXCELLENT);
  c->set_sendperiod(1);
  c->set_receivemultiplier(1);
  auto* ipo = m.mutable_ipodata();
  set_joint_values(*ipo->mutable_jointposition(), kSeven.data());
  ipo->set_clientcommandmode(POSITION);
  ipo->set_overlaytype(JOINT);
  ipo->set_trackingperformance(0.9375);
  if (everything) {
    fri_fill_io(*d->add_readiorequest(), "Ethercat_X3.Input1", BOOLEAN);
    fri_fill_io(*d->add_readiorequest(), "Ethercat_X3.Analog1", ANALOG);
    fri_fill_transformation(*m.add_requestedtransformations(), "TCP");
    fill_end(*m.mutable_endofmessagedata());
  }
  return m;
}

FRICommandMessage fri_full_command(bool everything) {
  FRICommandMessage m;
  m.mutable_header()->set_messageidentifier(kCommandMessageId);
  m.mutable_header()->set_sequencecounter(4000000000u);
  m.mutable_header()->set_reflectedsequencecounter(123456);
  auto* c = m.mutable_commanddata();
  set_joint_values(*c->mutable_jointposition(), kSeven.data());
  set_joint_values(*c->mutable_jointtorque(), kQ.data());
  for (int i = 0; i < 6; ++i) c->mutable_cartesianwrenchfeedforward()->add_element(i - 2.5);
  if (everything) {
    fri_fill_transformation(*c->add_commandedtransformations(), "Tool");
    fri_fill_io(*c->add_writeiorequest(), "Ethercat_X3.Output2", DIGITAL);
    fill_end(*m.mutable_endofmessagedata());
  }
  return m;
}

}  // namespace spacehil::test
