// Helpers shared by the tests: a fresh temporary folder, running the CLI and capturing its
// output, and the shared test context (device from $LUCENT_DEVICE; no device = test failure).
#pragma once
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "lucent/context.hpp"

namespace lucent::test {

/// A new empty folder under the system temp dir, removed when the object goes.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "lucent-test-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() { std::error_code ec; std::filesystem::remove_all(path_, ec); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct CliResult {
  int code = -1;
  std::string out, err;
};

/// Runs `lucent <args>` through the shell (args are shell words), capturing stdout and stderr.
/// `env` is prepended (e.g. "LUCENT_DEVICE=x").
inline CliResult run_cli(const std::string& args, const std::string& env = {}) {
  TempDir t;
  const std::string o = t.file("out"), e = t.file("err");
  const std::string cmd = env + " '" LUCENT_CLI "' " + args + " >'" + o + "' 2>'" + e + "' </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  r.out = read_text(o);
  r.err = read_text(e);
  return r;
}

/// One Context per test process (device from $LUCENT_DEVICE). Throws if there is no device,
/// so a machine without OpenCL fails the tests instead of skipping them.
inline Context& context() {
  static Context ctx = Context::from_env();
  return ctx;
}

}  // namespace lucent::test
