// A progress bar on stderr with rate and ETA; silent when stderr is not a terminal
// (or with --quiet), so logs and CI output stay clean.
#pragma once
#include <chrono>
#include <string>

#include "lucent/progress.hpp"

namespace lucent::cli {

class ProgressBar {
 public:
  /// `label` is printed before the bar; `unit` names what `total` counts (for the rate).
  ProgressBar(std::string label, double total = 1.0, std::string unit = {}, bool quiet = false);
  ~ProgressBar();
  void update(double fraction, const std::string& status = {});
  void done();
  /// A ProgressFn that forwards to this bar.
  ProgressFn fn();

 private:
  std::string label_, unit_;
  double total_;
  bool enabled_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace lucent::cli
