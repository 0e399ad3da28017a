#pragma once
// The clock of the FE solve's stages (private header): each stage's wall time and the peak
// memory at its end go into Solution::costs, and a line to the progress callback.
#include <chrono>
#include <functional>
#include <sstream>
#include <string>

#include "gearvib/fem/model.hpp"

namespace gearvib::fem {

class StageClock {
 public:
  StageClock(Solution& s, const std::function<void(const std::string&)>& progress) : s_(s), progress_(progress) {}
  void start() { t0_ = std::chrono::steady_clock::now(); }
  /// Ends a stage: its cost, and "stage: detail (seconds, peak MB)" to the progress callback.
  void done(const std::string& stage, const std::string& detail) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    s_.costs.push_back({stage, seconds, peak_rss_mb()});
    if (progress_) {
      std::ostringstream line;
      line.precision(3);
      line << stage << ": " << detail << " (" << seconds << " s, peak " << static_cast<long>(peak_rss_mb()) << " MB)";
      progress_(line.str());
    }
    start();
  }
  /// A progress line within a stage.
  void say(const std::string& text) const {
    if (progress_) progress_(text);
  }

 private:
  Solution& s_;
  const std::function<void(const std::string&)>& progress_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace gearvib::fem
