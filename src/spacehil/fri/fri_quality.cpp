#include "spacehil/fri/fri_quality.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

namespace spacehil::fri {
void validate(const QualityThresholds& t) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("FRI quality: " + what); };
  if (!std::isfinite(t.answer_deadline) || t.answer_deadline < 0.0) bad("answer deadline must be >= 0 s");
  if (!std::isfinite(t.window) || t.window <= 0.0) bad("window must be > 0 s");
  if (t.min_window_answers < 1) bad("min_window_answers must be >= 1");
  if (t.min_judged_answers < 1) bad("min_judged_answers must be >= 1");
  if (!(t.fair >= 0.0 && t.fair <= t.good && t.good <= t.excellent && t.excellent <= 1.0))
    bad("thresholds must satisfy 0 <= fair <= good <= excellent <= 1");
  if (!std::isfinite(t.excellent_mean_latency) || t.excellent_mean_latency <= 0.0)
    bad("excellent_mean_latency must be > 0");
}

QualityMonitor::QualityMonitor(double send_period, int receive_multiplier, const QualityThresholds& th)
    : th_(th), multiplier_(std::max(1, receive_multiplier)) {
  validate(th);
  if (!(send_period > 0.0)) throw std::invalid_argument("FRI quality: send period must be > 0");
  deadline_ = th.answer_deadline > 0.0 ? th.answer_deadline : send_period;
  int w = static_cast<int>(std::ceil(th.window / send_period - 1e-9));
  w = std::max(w, th.min_window_answers * multiplier_);
  w = (w + multiplier_ - 1) / multiplier_ * multiplier_;  // whole answer periods
  window_ = w;
  // Room for the window plus the messages still waiting to be judged (deadline) and some slack.
  const int pending = static_cast<int>(std::ceil(deadline_ / send_period)) + 2;
  const auto size = std::bit_ceil(static_cast<std::uint32_t>(w + pending + 16));
  ring_.assign(size, Slot{});
  mask_ = size - 1;
}

void QualityMonitor::sent(std::uint32_t sequence, double t) {
  Slot& s = ring_[sequence & mask_];
  s.sequence = sequence;
  s.sent = t;
  s.latency = -1.0;
  s.valid = true;
  newest_ = sequence;
  any_ = true;
}

double QualityMonitor::answered(std::uint32_t reflected, double arrival) {
  if (!any_) return -1.0;
  // Within the ring behind the newest message (uint32 arithmetic wraps like the counters).
  if (newest_ - reflected > mask_) return -1.0;
  Slot& s = ring_[reflected & mask_];
  if (!s.valid || s.sequence != reflected || s.latency >= 0.0) return -1.0;
  s.latency = std::max(0.0, arrival - s.sent);
  return s.latency;
}

FRIConnectionQuality QualityMonitor::evaluate(double now) {
  int judged = 0, on_time = 0, answered = 0;
  double latency_sum = 0.0;
  if (any_) {
    for (std::uint32_t k = 0; k <= mask_ && judged < window_; ++k) {
      const std::uint32_t seq = newest_ - k;
      const Slot& s = ring_[seq & mask_];
      if (!s.valid || s.sequence != seq) break;  // before the session's first message
      if (s.sent + deadline_ > now) continue;    // still within its deadline: not judged yet
      ++judged;
      if (s.latency >= 0.0) {
        ++answered;
        latency_sum += s.latency;
        if (s.latency <= deadline_) ++on_time;
      }
    }
  }
  judged_ = judged;
  const int expected = judged / multiplier_;
  on_time_fraction_ = expected > 0 ? std::min(1.0, static_cast<double>(on_time) / expected) : 0.0;
  mean_latency_ = answered > 0 ? latency_sum / answered : 0.0;
  if (expected < th_.min_judged_answers) return POOR;
  const double f = on_time_fraction_;
  if (f >= th_.excellent && mean_latency_ <= th_.excellent_mean_latency * deadline_) return EXCELLENT;
  if (f >= th_.good) return GOOD;
  if (f >= th_.fair) return FAIR;
  return POOR;
}

}  // namespace spacehil::fri
