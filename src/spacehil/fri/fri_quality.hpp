#pragma once
// Connection quality of the FRI controller, from the answers' latency and loss (facts sheet
// section 9: the controller keeps sending every sendPeriod, relates answers to its own cycles by
// header.reflectedSequenceCounter, and late or missing answers count against `quality`; KUKA
// does not publish its thresholds, so these are ours, documented in docs/fri_testbed.md).
//
// Every monitoring message sent is recorded (sequence counter, send time). An answer reflects
// one of them; its latency is its arrival time (kernel time stamp, plus any injected delay)
// minus that message's send time. An answer is ON TIME when its latency <= the answer deadline
// (default: one send period, i.e. it is there before the controller's next cycle).
//
// Window: the newest W monitoring messages that are old enough to be judged (sent at least one
// deadline ago), W = the window time / sendPeriod rounded up to a multiple of the receive
// multiplier N and to at least min_window_answers * N. The client answers every N-th message
// (section 8), so W / N answers are expected; the on-time fraction is
//   f = (answers on time to messages in the window) / floor(judged / N), capped at 1.
// Quality:
//   EXCELLENT  f >= excellent and the window's mean answer latency <= excellent_mean_latency
//              x deadline
//   GOOD       f >= good
//   FAIR       f >= fair
//   POOR       otherwise, or fewer than min_judged_answers answers expected so far.
// A late answer and a lost one count alike (neither was there in time); a late answer is still
// applied as a command.
#include <cstdint>
#include <vector>

#include "spacehil/fri/fri_codec.hpp"
#include "spacehil/util/log_histogram.hpp"

namespace spacehil::fri {

struct QualityThresholds {
  double answer_deadline = 0.0;  // s; 0: one send period
  double window = 0.2;           // s of monitoring messages
  int min_window_answers = 10;   // the window holds at least this many expected answers
  int min_judged_answers = 5;    // fewer expected answers judged so far: POOR
  double excellent = 0.99;       // on-time fractions
  double good = 0.90;
  double fair = 0.50;
  double excellent_mean_latency = 0.5;  // x deadline
};

// Throws std::invalid_argument naming the field.
void validate(const QualityThresholds& t);

class QualityMonitor {
 public:
  QualityMonitor(double send_period, int receive_multiplier, const QualityThresholds& thresholds);

  void sent(std::uint32_t sequence, double t);
  // The answer to `reflected` arrived at `arrival`: returns its latency [s], or -1 when
  // `reflected` is not a recent message of ours (unknown, too old, or already answered).
  double answered(std::uint32_t reflected, double arrival);
  FRIConnectionQuality evaluate(double now);

  double deadline() const { return deadline_; }
  int window_messages() const { return window_; }
  // Of the latest evaluate():
  double on_time_fraction() const { return on_time_fraction_; }
  double mean_latency() const { return mean_latency_; }
  int judged_messages() const { return judged_; }

 private:
  struct Slot {
    std::uint32_t sequence = 0;
    double sent = 0.0;
    double latency = -1.0;  // < 0: not answered
    bool valid = false;
  };
  QualityThresholds th_;
  int multiplier_ = 1;
  double deadline_ = 0.0;
  int window_ = 0;
  std::vector<Slot> ring_;
  std::uint32_t mask_ = 0;
  std::uint32_t newest_ = 0;
  bool any_ = false;
  double on_time_fraction_ = 0.0, mean_latency_ = 0.0;
  int judged_ = 0;
};


}  // namespace spacehil::fri
