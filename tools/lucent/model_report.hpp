// Table-I style reporting of models shared by `fit`, `eval` and `bench nmf`: one row per model
// (resolution, terms, original and factored size, min/avg/max L1 and L2 relative errors) for
// people, and the same facts as JSON for scripts.
#pragma once
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lucent/model.hpp"

namespace lucent::cli {

struct ModelRow {
  std::string name;  ///< file name or label
  const Model* model = nullptr;
  ModelErrors errors;
};

double mib(double bytes);

/// {"file", "kind", "width", "height", "radius", "terms", "knots", "factored_bytes", "ratio",
///  "l1": {min, avg, max}, "l2": {...}, "l2_global", and with per_channel "channels": [...]}
nlohmann::json model_json(const ModelRow& row, std::size_t original_bytes, bool per_channel);

/// Prints the table (header + one line per model) to stdout; with per_channel adds one line per
/// channel under each model.
void print_table(const std::vector<ModelRow>& rows, std::size_t original_bytes, bool per_channel);

}  // namespace lucent::cli
