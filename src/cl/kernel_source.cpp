// Kernel sources: the table embedded at build time, or files under $LUCENT_KERNEL_DIR
// (kernel development without rebuilding). `#include "x"` lines are resolved here, once each.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <string_view>

#include "cl/runtime.hpp"

namespace lucent::cl {

namespace embedded {
struct Entry { const char* name; std::string_view source; };
extern const Entry kTable[];
extern const std::size_t kCount;
}  // namespace embedded

namespace {

std::string load_one(const std::string& file) {
  if (const char* dir = std::getenv("LUCENT_KERNEL_DIR"); dir && *dir) {
    const auto path = std::filesystem::path(dir) / file;
    std::ifstream f(path, std::ios::binary);
    if (!f)
      throw InputError(path.string(), "",
                       "kernel file '" + file + "' not found in LUCENT_KERNEL_DIR=" + dir +
                           " (unset LUCENT_KERNEL_DIR to use the kernels built into the library)");
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }
  for (std::size_t i = 0; i < embedded::kCount; ++i)
    if (file == embedded::kTable[i].name) return std::string(embedded::kTable[i].source);
  throw Error("kernel file '" + file + "' is not embedded in this lucent build");
}

void expand(const std::string& file, std::set<std::string>& seen, std::string& out, int depth) {
  if (depth > 16) throw Error("kernel includes nested too deeply at '" + file + "'");
  if (!seen.insert(file).second) return;
  std::istringstream in(load_one(file));
  std::string line;
  int lineno = 0;
  out += "#line 1 \"" + file + "\"\n";
  while (std::getline(in, line)) {
    ++lineno;
    const auto p = line.find_first_not_of(" \t");
    if (p != std::string::npos && line.compare(p, 8, "#include") == 0) {
      const auto a = line.find('"', p), b = line.find('"', a + 1);
      if (a != std::string::npos && b != std::string::npos) {
        expand(line.substr(a + 1, b - a - 1), seen, out, depth + 1);
        out += "#line " + std::to_string(lineno + 1) + " \"" + file + "\"\n";
        continue;
      }
    }
    out += line;
    out += '\n';
  }
}

}  // namespace

std::string Runtime::kernel_source(const std::string& file) {
  std::set<std::string> seen;
  std::string out;
  expand(file, seen, out, 0);
  return out;
}

}  // namespace lucent::cl
