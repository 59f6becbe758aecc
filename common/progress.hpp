// Progress of long work, printed to a stream every tenth of the total: done of total, rate and
// the estimated time left.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace gmp {

class Progress {
 public:
  /// Does not own `out`; pass nullptr to stay silent.
  Progress(std::string label, long total, std::FILE* out)
      : label_(std::move(label)), total_(total), out_(out), start_(Clock::now()) {}

  /// Reports `done` items of the total if another tenth has passed.
  void update(long done) {
    if (!out_ || total_ <= 0) return;
    const int tenth = static_cast<int>((10 * done) / total_);
    if (tenth <= last_tenth_) return;
    last_tenth_ = tenth;
    const double s = seconds();
    const double rate = s > 0 ? done / s : 0.0;
    const double left = rate > 0 ? (total_ - done) / rate : 0.0;
    std::fprintf(out_, "%s: %3d%% (%ld of %ld), %.3g /s, %.1f s elapsed, %.1f s left\n",
                 label_.c_str(), 10 * tenth, done, total_, rate, s, left);
    std::fflush(out_);
  }
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  long total_;
  std::FILE* out_;
  Clock::time_point start_;
  int last_tenth_ = 0;
};

}  // namespace gmp
