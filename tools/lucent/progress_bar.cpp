// ProgressBar: redraws one stderr line at most ~10 times a second.
#include "progress_bar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace lucent::cli {

ProgressBar::ProgressBar(std::string label, double total, std::string unit, bool quiet)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total),
      enabled_(!quiet && isatty(fileno(stderr))), start_(std::chrono::steady_clock::now()), last_() {}

ProgressBar::~ProgressBar() { done(); }

void ProgressBar::update(double fraction, const std::string& status) {
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (fraction < 1.0 && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const double el = std::chrono::duration<double>(now - start_).count();
  const int width = 30, filled = static_cast<int>(fraction * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, '.');
  char rate[64] = "";
  if (!unit_.empty() && el > 0) std::snprintf(rate, sizeof rate, " %.3g %s/s", fraction * total_ / el, unit_.c_str());
  char eta[32] = "";
  if (fraction > 0 && fraction < 1) std::snprintf(eta, sizeof eta, " ETA %.0fs", el * (1 - fraction) / fraction);
  std::fprintf(stderr, "\r%s [%s] %3.0f%%%s%s %s\033[K", label_.c_str(), bar.c_str(), fraction * 100, rate, eta,
               status.c_str());
  std::fflush(stderr);
}

void ProgressBar::done() {
  if (!enabled_ || finished_) return;
  update(1.0);
  std::fprintf(stderr, "\n");
  finished_ = true;
}

ProgressFn ProgressBar::fn() {
  return [this](double f, const std::string& s) { update(f, s); };
}

}  // namespace lucent::cli
