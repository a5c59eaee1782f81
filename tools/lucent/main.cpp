// Entry point of the `lucent` tool: registers the subcommands and turns exceptions into
// a message on stderr and a non-zero exit code.
#include <cstdio>
#include <exception>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "commands.hpp"
#include "io/temp_file.hpp"
#include "lucent/error.hpp"
#include "lucent/version.hpp"

namespace {
// Every block of 256 KiB or more in pages of its own, returned to the system when freed. glibc's
// default threshold grows to the size of the largest block freed (up to 32 MiB), after which the
// fit's per-channel arrays (1-4 MB factor and knot planes, row blocks) come from the heap and its
// holes stay resident: measured on a 108 x 108, R = 17 fit, peak 2.01x -> 1.94x the sample
// (docs/fitting.md, memory). Embedding programs choose their own policy (mallopt or
// GLIBC_TUNABLES=glibc.malloc.mmap_threshold=262144).
void set_allocator_policy() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 256 * 1024);
#endif
}

// An option given an empty value (`--subedit ''`, `-o ""`) is a mistake, never "absent": the
// commands test optional paths with empty(), so without this `--subedit ''` silently did nothing.
void refuse_empty_values(CLI::App& app) {
  for (CLI::Option* opt : app.get_options())
    if (opt->get_type_size_min() > 0) {
      const std::string name = opt->get_name();
      // An InputError, not a CLI11 ValidationError: bad input exits 1 (docs/formats.md).
      opt->check(CLI::Validator(
          [name](std::string& v) {
            if (v.empty()) throw lucent::InputError("", name, "the value is empty");
            return std::string();
          },
          "", "non-empty"));
    }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) refuse_empty_values(*sub);
}
}  // namespace

int main(int argc, char** argv) {
  set_allocator_policy();
  CLI::App app{"lucent " LUCENT_VERSION_STRING " - measured anisotropic heterogeneous translucent materials (OpenCL)"};
  lucent::io::install_signal_cleanup();  // Ctrl-C / SIGTERM leave no temp file behind
  app.require_subcommand(1);
  app.set_version_flag("--version", LUCENT_VERSION_STRING);
  lucent::cli::add_devices_command(app);
  lucent::cli::add_bench_command(app);
  lucent::cli::add_import_command(app);
  lucent::cli::add_info_command(app);
  lucent::cli::add_fit_command(app);
  lucent::cli::add_eval_command(app);
  lucent::cli::add_acquire_command(app);
  lucent::cli::add_edit_command(app);
  lucent::cli::add_view_command(app);
  lucent::cli::add_render_command(app);
  refuse_empty_values(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {  // a BuildError's what() carries the build log (once)
    std::fprintf(stderr, "lucent: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
