// Internal: the on-disk cache of compiled OpenCL program binaries.
// Entries are keyed by source, build options, platform version, device and driver version,
// written atomically, and verified (key and checksum) before use.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace lucent::cl {

/// $LUCENT_CACHE_DIR, else $XDG_CACHE_HOME/lucent, else $HOME/.cache/lucent ("" if none).
std::string cache_dir();

std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h = 14695981039346656037ull);

class ProgramCache {
 public:
  explicit ProgramCache(std::string dir) : dir_(std::move(dir)) {}
  bool enabled() const { return !dir_.empty(); }
  /// Path of the entry for `key`.
  std::string path_for(const std::string& key) const;
  /// The stored binary, or nullopt on a miss. A corrupt, truncated or mismatched entry is
  /// deleted and reported through `discarded`.
  std::optional<std::vector<unsigned char>> load(const std::string& key, bool* discarded) const;
  /// Whether an entry for `key` exists as a regular file (not verified: load() does that).
  bool contains(const std::string& key) const;
  /// Stores atomically (temp file + rename); failures are ignored (the cache is an optimisation).
  void store(const std::string& key, const std::vector<unsigned char>& binary) const;
  /// Removes an entry (e.g. a binary the driver refused).
  void remove(const std::string& key) const;

 private:
  std::string dir_;
};

}  // namespace lucent::cl
