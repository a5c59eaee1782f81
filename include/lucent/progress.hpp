// Progress reporting: long library calls take a callback; the CLI draws a bar on stderr.
#pragma once
#include "lucent/export.hpp"
#include <functional>
#include <string>

LUCENT_API_BEGIN
namespace lucent {

/// Called with the fraction done in [0, 1] and a short status text (e.g. "obj 1.23e-2").
/// May be empty. Must not throw.
using ProgressFn = std::function<void(double fraction, const std::string& status)>;

}  // namespace lucent
LUCENT_API_END
