// Table-I rows of models (see model_report.hpp): sizes in MiB with the compression ratio, and the
// per-point relative errors of DESIGN §1.3.
#include "model_report.hpp"

#include <fmt/core.h>

namespace lucent::cli {

double mib(double bytes) {
  return bytes / (1024.0 * 1024.0);
}

namespace {
nlohmann::json stats(const ErrorStats& e) {
  return {{"min", e.min}, {"avg", e.avg}, {"max", e.max}};
}
std::string triple(const ErrorStats& e) {
  return fmt::format("{:.4f}/{:.4f}/{:.4f}", e.min, e.avg, e.max);
}
}  // namespace

nlohmann::json model_json(const ModelRow& row, std::size_t original_bytes, bool per_channel) {
  const Model& m = *row.model;
  const double fact = double(m.factored_bytes());
  nlohmann::json j = {{"file", row.name},
                      {"kind", to_string(m.kind())},
                      {"width", m.width()},
                      {"height", m.height()},
                      {"radius", m.radius()},
                      {"terms", m.terms()},
                      {"knots", m.knot_count()},
                      {"original_bytes", original_bytes},
                      {"factored_bytes", m.factored_bytes()},
                      {"ratio", fact > 0 ? double(original_bytes) / fact : 0.0},
                      {"l1", stats(row.errors.l1)},
                      {"l2", stats(row.errors.l2)},
                      {"l2_global", row.errors.l2_global}};
  if (per_channel) {
    static const char* kName[kChannels] = {"R", "G", "B"};
    for (int c = 0; c < kChannels; ++c)
      j["channels"].push_back({{"channel", kName[c]},
                               {"l1", stats(row.errors.l1_channel[c])},
                               {"l2_global", row.errors.l2_global_channel[c]}});
  }
  return j;
}

void print_table(const std::vector<ModelRow>& rows, std::size_t original_bytes, bool per_channel) {
  fmt::print("{:<24} {:<8} {:>9} {:>5} {:>5} {:>10} {:>10} {:>7}  {:<22} {:<22} {:>8}\n", "model", "kind", "res",
             "terms", "knots", "orig MiB", "fact MiB", "ratio", "L1 min/avg/max", "L2 min/avg/max", "L2 all");
  for (const ModelRow& r : rows) {
    const Model& m = *r.model;
    const double fact = double(m.factored_bytes());
    fmt::print("{:<24} {:<8} {:>9} {:>5} {:>5} {:>10.2f} {:>10.2f} {:>7.1f}  {:<22} {:<22} {:>8.4f}\n", r.name,
               to_string(m.kind()), fmt::format("{}x{}", m.width(), m.height()), m.terms(), m.knot_count(),
               mib(double(original_bytes)), mib(fact), fact > 0 ? double(original_bytes) / fact : 0.0,
               triple(r.errors.l1), triple(r.errors.l2), r.errors.l2_global);
    if (!per_channel) continue;
    static const char* kName[kChannels] = {"R", "G", "B"};
    for (int c = 0; c < kChannels; ++c)
      fmt::print("  channel {:<14} {:>79}  {:<22} {:>8.4f}\n", kName[c], triple(r.errors.l1_channel[c]), "",
                 r.errors.l2_global_channel[c]);
  }
}

}  // namespace lucent::cli
