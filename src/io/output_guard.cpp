// OutputSet (output_guard.hpp): identity and writability checks before work, staged writes,
// commit-all-or-nothing. Identity is (st_dev, st_ino) for files that exist, the weakly canonical
// absolute path otherwise, so "m.exr", "./m.exr", "d/../m.exr", links and hard links all clash.
#include "io/output_guard.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "io/temp_file.hpp"
#include "lucent/error.hpp"

namespace lucent {

namespace fs = std::filesystem;

namespace {

struct Identity {
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  mode_t mode = 0;
  std::string canonical;
};

Identity identify(const std::string& path) {
  Identity id;
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  const fs::path canon = ec ? fs::path(path) : fs::weakly_canonical(abs, ec);
  id.canonical = (ec ? abs : canon).lexically_normal().string();
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    id.mode = st.st_mode;
  }
  return id;
}

bool same_file(const Identity& a, const Identity& b) {
  if (a.exists && b.exists) return a.dev == b.dev && a.ino == b.ino;
  return a.canonical == b.canonical;
}

std::string folder_of(const std::string& path) {
  const fs::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

/// Creates and removes a file in `folder`, so an unwritable folder fails before the work.
void probe_writable(const std::string& folder, const std::string& output, const std::string& option) {
  try {
    io::TempFile probe((fs::path(folder) / ".lucent-write-probe").string());
  } catch (const InputError& e) {
    throw InputError(output, option, "cannot write into the folder '" + folder + "': " + e.what());
  }
}

}  // namespace

struct OutputSet::Impl {
  struct Input {
    std::string path, option;
    Identity id;
  };
  struct Dir {
    std::string path, option;
    Identity id;
    std::string staging;  // temp folder for a folder that did not exist
    bool committed = false;
  };
  struct Output {
    std::string path, option;
    int dir = -1;  // index into dirs when declared inside an output folder
    std::unique_ptr<io::TempFile> temp;
  };
  std::vector<Input> inputs;
  std::vector<Dir> dirs;
  std::vector<Output> outputs;

  Output& find(const std::string& path) {
    for (auto& o : outputs)
      if (o.path == path) return o;
    throw std::logic_error("OutputSet: '" + path + "' was not declared as an output");
  }
};

OutputSet::OutputSet() : impl_(std::make_unique<Impl>()) {}

OutputSet::~OutputSet() {
  for (auto& o : impl_->outputs) o.temp.reset();
  for (auto& d : impl_->dirs)
    if (!d.staging.empty() && !d.committed) {
      std::error_code ec;
      fs::remove_all(d.staging, ec);
      io::unregister_temp_path(d.staging);
    }
}

void OutputSet::input(const std::string& path, const std::string& option) {
  if (path.empty()) throw InputError("", option, "the input file name is empty");
  Identity id = identify(path);
  if (!id.exists) throw InputError(path, option, "no such file");
  if (S_ISDIR(id.mode)) throw InputError(path, option, "is a folder, expected a file");
  if (!S_ISREG(id.mode))
    throw InputError(path, option, "is not a regular file (a FIFO, socket or device cannot be read as an input)");
  impl_->inputs.push_back({path, option, std::move(id)});
}

void OutputSet::input_dir(const std::string& path, const std::string& option) {
  if (path.empty()) throw InputError("", option, "the input folder name is empty");
  const Identity id = identify(path);
  if (!id.exists) throw InputError(path, option, "no such folder");
  if (!S_ISDIR(id.mode)) throw InputError(path, option, "is not a folder");
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(path, ec)) {
    const std::string file = entry.path().string();
    Identity fid = identify(file);
    if (fid.exists && S_ISREG(fid.mode)) impl_->inputs.push_back({file, option, std::move(fid)});
  }
  if (ec) throw InputError(path, option, "cannot list the folder: " + ec.message());
}

void OutputSet::output(const std::string& path, const std::string& option) {
  if (path.empty()) throw InputError("", option, "the output file name is empty");
  Impl::Output o{path, option, -1, nullptr};
  const std::string parent = identify(folder_of(path)).canonical;
  for (std::size_t d = 0; d < impl_->dirs.size(); ++d)
    if (impl_->dirs[d].id.canonical == parent) o.dir = static_cast<int>(d);
  impl_->outputs.push_back(std::move(o));
}

void OutputSet::output_dir(const std::string& path, const std::string& option) {
  if (path.empty()) throw InputError("", option, "the output folder name is empty");
  impl_->dirs.push_back({path, option, identify(path), {}, false});
}

void OutputSet::check() const {
  for (const auto& d : impl_->dirs) {
    const Identity now = identify(d.path);
    if (now.exists && !S_ISDIR(now.mode)) throw InputError(d.path, d.option, "exists and is not a folder");
    const std::string where = now.exists ? d.path : folder_of(d.path);
    const Identity parent = identify(where);
    if (!parent.exists || !S_ISDIR(parent.mode))
      throw InputError(d.path, d.option, "the folder '" + where + "' does not exist");
    probe_writable(where, d.path, d.option);
    for (const auto& in : impl_->inputs)
      if (now.exists && same_file(now, in.id))
        throw InputError(d.path, d.option, "is the input given as " + in.option + " (" + in.path + ")");
  }
  std::vector<Identity> ids;
  std::vector<std::string> probed;
  for (const auto& o : impl_->outputs) {
    Identity id = identify(o.path);
    if (id.exists && S_ISDIR(id.mode)) throw InputError(o.path, o.option, "is a folder; give a file name");
    for (const auto& in : impl_->inputs)
      if (same_file(id, in.id))
        throw InputError(o.path, o.option,
                         "is the same file as the input given as " + in.option + " (" + in.path +
                             "); writing it would destroy the input");
    for (std::size_t k = 0; k < ids.size(); ++k)
      if (same_file(id, ids[k]))
        throw InputError(o.path, o.option,
                         "is also the output of " + impl_->outputs[k].option + " (" + impl_->outputs[k].path + ")");
    if (o.dir < 0) {
      const std::string folder = folder_of(o.path);
      const Identity f = identify(folder);
      if (!f.exists || !S_ISDIR(f.mode))
        throw InputError(o.path, o.option, "the folder '" + folder + "' of the output does not exist");
      if (std::find(probed.begin(), probed.end(), f.canonical) == probed.end()) {
        probe_writable(folder, o.path, o.option);
        probed.push_back(f.canonical);
      }
    }
    ids.push_back(std::move(id));
  }
}

std::string OutputSet::stage(const std::string& path) {
  Impl::Output& o = impl_->find(path);
  if (o.temp) return o.temp->path();
  std::string target = o.path;
  if (o.dir >= 0) {
    Impl::Dir& d = impl_->dirs[static_cast<std::size_t>(o.dir)];
    if (!identify(d.path).exists) {
      if (d.staging.empty()) d.staging = io::make_temp_dir(d.path);
      target = (fs::path(d.staging) / fs::path(o.path).filename()).string();
    }
  }
  o.temp = std::make_unique<io::TempFile>(target);
  o.temp->close();
  return o.temp->path();
}

void OutputSet::commit() {
  for (const auto& o : impl_->outputs)
    if (!o.temp) throw std::logic_error("OutputSet::commit: output '" + o.path + "' was never staged");
  for (auto& o : impl_->outputs) {
    o.temp->commit();
  }
  for (auto& d : impl_->dirs) {
    if (d.staging.empty()) continue;
    std::error_code ec;
    fs::rename(d.staging, d.path, ec);
    if (ec) throw InputError(d.path, d.option, "cannot create the output folder: " + ec.message());
    d.committed = true;
    io::unregister_temp_path(d.staging);
    io::sync_dir_of(d.path);
  }
}

}  // namespace lucent
