// ProgramCache: entry = magic, version, key length, key, binary length, FNV-1a of the binary,
// binary. Storing the whole key (not only its hash) makes a hash collision a plain miss.
#include "cl/program_cache.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

namespace lucent::cl {

namespace fs = std::filesystem;

namespace {
constexpr char kMagic[8] = {'L', 'U', 'C', 'N', 'T', 'P', 'C', '1'};
constexpr std::uint32_t kVersion = 1;

template <class T>
void put(std::string& s, T v) { s.append(reinterpret_cast<const char*>(&v), sizeof v); }
template <class T>
bool get(const std::string& s, std::size_t& at, T& v) {
  if (at + sizeof v > s.size()) return false;
  std::memcpy(&v, s.data() + at, sizeof v);
  at += sizeof v;
  return true;
}
enum class Entry { Missing, NotAFile, Read };

/// Reads a cache entry without ever blocking (O_NONBLOCK, then fstat: only regular files are read)
/// or throwing: an unreadable entry is a miss.
Entry read_entry(const std::string& path, std::string& out) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return errno == EISDIR ? Entry::NotAFile : Entry::Missing;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Entry::NotAFile;
  }
  // No program binary is near 1 GiB: a larger entry is damage, read as empty (then discarded).
  out.resize(st.st_size > (std::int64_t(1) << 30) ? 0 : static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t r = ::read(fd, out.data() + done, out.size() - done);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    done += static_cast<std::size_t>(r);
  }
  ::close(fd);
  out.resize(done);  // a short read fails the length and checksum test below: discarded
  return Entry::Read;
}

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::string cache_dir() {
  if (const char* d = std::getenv("LUCENT_CACHE_DIR")) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/lucent";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/lucent";
  return {};
}

std::string ProgramCache::path_for(const std::string& key) const {
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.clbin",
                static_cast<unsigned long long>(fnv1a64(key.data(), key.size())));
  return (fs::path(dir_) / name).string();
}

bool ProgramCache::contains(const std::string& key) const {
  std::error_code ec;
  return enabled() && fs::is_regular_file(path_for(key), ec);
}

std::optional<std::vector<unsigned char>> ProgramCache::load(const std::string& key, bool* discarded) const {
  if (discarded) *discarded = false;
  if (!enabled()) return std::nullopt;
  const std::string path = path_for(key);
  std::string s;
  switch (read_entry(path, s)) {
    case Entry::Missing:
      return std::nullopt;
    case Entry::NotAFile: {
      // A folder (or FIFO, ...) where an entry belongs is damage too: remove it when that is safe
      // (an empty folder, a FIFO; never a folder with files in it), else it stays a plain miss.
      std::error_code ec;
      if (fs::remove(path, ec) && discarded) *discarded = true;
      return std::nullopt;
    }
    case Entry::Read:
      break;
  }
  std::size_t at = sizeof kMagic;
  std::uint32_t version = 0;
  std::uint64_t klen = 0, blen = 0, sum = 0;
  const bool header = s.size() >= sizeof kMagic && std::memcmp(s.data(), kMagic, sizeof kMagic) == 0 &&
                      get(s, at, version) && version == kVersion && get(s, at, klen) && at + klen <= s.size();
  // Another key with the same hash is a miss, not damage: store() will replace it.
  if (header && (klen != key.size() || s.compare(at, klen, key) != 0)) return std::nullopt;
  bool ok = header;
  if (ok) {
    at += klen;
    ok = get(s, at, blen) && get(s, at, sum) && blen > 0 && at + blen == s.size() &&
         fnv1a64(s.data() + at, blen) == sum;
  }
  if (!ok) {
    std::error_code ec;
    fs::remove(path, ec);
    if (discarded) *discarded = true;
    return std::nullopt;
  }
  return std::vector<unsigned char>(s.begin() + static_cast<std::ptrdiff_t>(at), s.end());
}

void ProgramCache::store(const std::string& key, const std::vector<unsigned char>& binary) const {
  if (!enabled() || binary.empty()) return;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) return;
  std::string s(kMagic, sizeof kMagic);
  put(s, kVersion);
  put(s, static_cast<std::uint64_t>(key.size()));
  s += key;
  put(s, static_cast<std::uint64_t>(binary.size()));
  put(s, fnv1a64(binary.data(), binary.size()));
  s.append(reinterpret_cast<const char*>(binary.data()), binary.size());
  const std::string path = path_for(key);
  const std::string tmp = path + ".tmp" + std::to_string(getpid()) + "-" + std::to_string(std::random_device{}());
  {
    std::ofstream f(tmp, std::ios::binary);
    f.write(s.data(), static_cast<std::streamsize>(s.size()));
    if (!f) {
      f.close();
      fs::remove(tmp, ec);
      return;
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) fs::remove(tmp, ec);
}

void ProgramCache::remove(const std::string& key) const {
  std::error_code ec;
  fs::remove(path_for(key), ec);
}

}  // namespace lucent::cl
