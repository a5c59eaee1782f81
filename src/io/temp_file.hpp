// Temporary files beside an output, renamed over it when complete (atomic writes), and the
// process-wide registry that removes every live temporary file when the process is killed by
// SIGINT, SIGTERM or SIGHUP (the CLI installs the handler; the library never installs one).
#pragma once
#include <cstddef>
#include <string>

namespace lucent::io {

/// `<target>.tmp-XXXXXX` created exclusively (mode 0666 minus umask), registered for removal on
/// signals. The destructor closes and removes it unless commit() renamed it over the target.
/// Every failure throws InputError naming the target.
class TempFile {
 public:
  explicit TempFile(std::string target);
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  const std::string& path() const { return path_; }
  const std::string& target() const { return target_; }
  /// The open descriptor (-1 after close()).
  int fd() const { return fd_; }

  /// Writes all bytes (retrying short writes and EINTR).
  void write_all(const void* data, std::size_t bytes);
  /// fsync + close; `pending_errno` (e.g. a stream's remembered write error) is reported first.
  void close(int pending_errno = 0);
  /// close() if still open, then renames the file over target() and syncs the folder.
  void commit();

 private:
  std::string target_, path_;
  int fd_ = -1;
  bool done_ = false;
};

/// Creates a folder `<target>.tmp-XXXXXX` beside `target` (registered like temp files).
std::string make_temp_dir(const std::string& target);

/// Registry of paths to remove if the process is killed. Registration is cheap and thread-safe;
/// paths longer than 4095 bytes or beyond 512 live entries are not registered (they are still
/// removed on every normal failure path, just not on a signal).
void register_temp_path(const std::string& path);
void unregister_temp_path(const std::string& path);

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove every registered path (files
/// first, then folders) and then re-raise the signal with its default action, so the exit status
/// still says which signal ended the process. Signals whose handler is not SIG_DFL are left
/// alone. For programs (the CLI), not for the library.
void install_signal_cleanup();

/// Fsyncs a folder so that a rename inside it is durable (errors ignored).
void sync_dir_of(const std::string& path);

/// strerror() text.
std::string errno_text(int err);

}  // namespace lucent::io
