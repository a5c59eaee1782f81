// TempFile and the signal-safe registry of temporary files (see temp_file.hpp). The handler only
// calls async-signal-safe functions (unlink, rmdir, signal, raise) over a fixed table of slots.
#include "io/temp_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <random>

#include "lucent/error.hpp"

namespace lucent::io {

namespace {

constexpr int kSlots = 512;
constexpr std::size_t kPathMax = 4096;

struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 being written, 2 live
  char path[kPathMax];
};
Slot g_slots[kSlots];
std::mutex g_mutex;  // serialises registration (the handler does not take it)

extern "C" void cleanup_handler(int sig) {
  for (int pass = 0; pass < 2; ++pass)
    for (int i = kSlots - 1; i >= 0; --i)
      if (g_slots[i].state.load(std::memory_order_acquire) == 2) {
        if (pass == 0)
          (void)::unlink(g_slots[i].path);
        else
          (void)::rmdir(g_slots[i].path);
      }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

std::string random_suffix() {
  static thread_local std::mt19937_64 rng([] {
    std::random_device rd;
    return (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ static_cast<std::uint64_t>(::getpid());
  }());
  static const char digits[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  std::string s = ".tmp-";
  for (int i = 0; i < 6; ++i) s += digits[rng() % (sizeof(digits) - 1)];
  return s;
}

}  // namespace

std::string errno_text(int err) {
  return std::strerror(err);
}

void register_temp_path(const std::string& path) {
  if (path.size() >= kPathMax) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  for (auto& slot : g_slots) {
    if (slot.state.load(std::memory_order_relaxed) != 0) continue;
    slot.state.store(1, std::memory_order_relaxed);
    std::memcpy(slot.path, path.c_str(), path.size() + 1);
    slot.state.store(2, std::memory_order_release);
    return;
  }
}

void unregister_temp_path(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_mutex);
  for (auto& slot : g_slots)
    if (slot.state.load(std::memory_order_relaxed) == 2 && path == slot.path) {
      slot.state.store(0, std::memory_order_release);
      return;
    }
}

void install_signal_cleanup() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction sa {};
    sa.sa_handler = cleanup_handler;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}

void sync_dir_of(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() : ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

// ---- TempFile ------------------------------------------------------------------------------------

TempFile::TempFile(std::string target) : target_(std::move(target)) {
  if (target_.empty()) throw InputError("", "", "an output file name is empty");
  for (int attempt = 0; attempt < 64; ++attempt) {
    std::string candidate = target_ + random_suffix();
    // Register before creating, so that no signal can leave the file behind.
    register_temp_path(candidate);
    fd_ = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ >= 0) {
      path_ = std::move(candidate);
      return;
    }
    const int err = errno;
    unregister_temp_path(candidate);
    if (err != EEXIST) throw InputError(target_, "", "cannot create the output file: " + errno_text(err));
  }
  throw InputError(target_, "", "cannot create a temporary file beside the output");
}

TempFile::~TempFile() {
  if (done_) return;
  if (fd_ >= 0) ::close(fd_);
  ::unlink(path_.c_str());
  unregister_temp_path(path_);
}

void TempFile::write_all(const void* data, std::size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t w = ::write(fd_, p, bytes);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw InputError(target_, "", "cannot write: " + errno_text(w < 0 ? errno : ENOSPC));
    p += w;
    bytes -= static_cast<std::size_t>(w);
  }
}

void TempFile::close(int pending_errno) {
  if (fd_ < 0) return;
  int err = pending_errno;
  if (!err && ::fsync(fd_) != 0) err = errno;
  if (::close(fd_) != 0 && !err) err = errno;
  fd_ = -1;
  if (err) throw InputError(target_, "", "cannot write: " + errno_text(err));
}

void TempFile::commit() {
  if (done_) return;
  close();
  if (std::rename(path_.c_str(), target_.c_str()) != 0)
    throw InputError(target_, "", "cannot write: " + errno_text(errno));
  done_ = true;
  unregister_temp_path(path_);
  sync_dir_of(target_);
}

std::string make_temp_dir(const std::string& target) {
  for (int attempt = 0; attempt < 64; ++attempt) {
    std::string candidate = target + random_suffix();
    register_temp_path(candidate);
    if (::mkdir(candidate.c_str(), 0777) == 0) return candidate;
    const int err = errno;
    unregister_temp_path(candidate);
    if (err != EEXIST) throw InputError(target, "", "cannot create the output folder: " + errno_text(err));
  }
  throw InputError(target, "", "cannot create a temporary folder beside the output");
}

}  // namespace lucent::io
