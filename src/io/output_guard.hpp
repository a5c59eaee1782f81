// OutputSet: the rules every command with output files follows (DESIGN §2): inputs must be
// existing regular files; outputs are checked before any long work (not empty, not a folder, the
// folder exists and is writable, not the same file as an input or another output, compared by
// file identity rather than by spelling); outputs are written to staged temp files and renamed
// over their targets only when every one of them was written. A pre-existing file is never
// removed, and no temp file survives a failure or SIGINT/SIGTERM (io::install_signal_cleanup).
#pragma once
#include <memory>
#include <string>
#include <vector>

namespace lucent {

namespace io {
class TempFile;
}

class OutputSet {
 public:
  OutputSet();
  ~OutputSet();  ///< removes every staged file that was not committed
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// An input file named by `option` (e.g. "sample", "--donor"): throws InputError(path, option,
  /// ...) now unless it exists and is a regular file (a FIFO or device would block a reader; a
  /// folder cannot be read).
  void input(const std::string& path, const std::string& option);
  /// An input folder: must exist; every regular file directly inside it counts as an input for
  /// the identity checks.
  void input_dir(const std::string& path, const std::string& option);
  /// An output file. An empty `path` is an error now; the rest is checked by check().
  void output(const std::string& path, const std::string& option);
  /// An output folder (created at commit() when missing; its parent must exist). Files inside it
  /// are declared with output() as usual.
  void output_dir(const std::string& path, const std::string& option);

  /// Checks every declared output: not empty, not an existing folder, its folder exists (or is a
  /// declared output folder) and accepts a new file (probed by creating and removing one), and
  /// it is not the same file as any input or any other output. Throws InputError naming the
  /// output, its option and, for clashes, the other file. Call before any long work.
  void check() const;

  /// The path to write output `path` to now (a temp file in its folder, or inside the staged
  /// output folder). Throws std::logic_error for an undeclared path. Call after check().
  std::string stage(const std::string& path);

  /// Renames every staged file over its target, then staged new folders into place. Every
  /// declared output must have been staged (std::logic_error otherwise: a bug in the command).
  /// Throws InputError naming the output when a rename fails (rare: the folder vanished; outputs
  /// renamed before it stay).
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lucent
