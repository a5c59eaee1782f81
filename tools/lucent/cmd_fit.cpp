// `lucent fit sample.exr --terms T -o model.exr [--subedit base.exr]`: fits our model (and
// optionally the SubEdit baseline) to a sample atlas and writes model files. Progress on stderr,
// a Table-I summary on stdout (JSON with --json); outputs appear only when everything succeeded.
#include <fmt/core.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lucent/error.hpp"
#include "lucent/fit.hpp"
#include "lucent/io.hpp"
#include "lucent/model_io.hpp"
#include "model_report.hpp"
#include "progress_bar.hpp"

namespace lucent::cli {

namespace {

struct FitArgs {
  std::string sample, output, subedit;
  FitOptions fit;
  std::string loss = "gkl";
  int subedit_samples = 0;  // 0: equal storage with our model
  bool json = false, quiet = false;
};

void check_output(const std::string& path, const char* option) {
  const std::filesystem::path p(path);
  const auto dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir))
    throw InputError(path, option, "the folder of the output file does not exist");
}

void run_fit(const FitArgs& a) {
  FitOptions o = a.fit;
  o.loss = nmf_loss_from_string(a.loss);
  // Cheap checks first, so that bad input fails before minutes of fitting.
  check_output(a.output, "-o");
  if (!a.subedit.empty()) check_output(a.subedit, "--subedit");
  std::vector<std::string> warnings;
  const Sample s = read_atlas(a.sample, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "lucent: warning: %s\n", w.c_str());
  check_fittable(s, a.sample);

  const Context ctx = Context::from_env();
  Model ours = [&] {
    ProgressBar bar("fit", 1.0, "", a.quiet);
    return fit_model(ctx, s, o, bar.fn());
  }();
  Model sub;
  if (!a.subedit.empty()) {
    SubEditOptions so;
    so.samples = a.subedit_samples > 0 ? a.subedit_samples : subedit_samples_for_equal_storage(o.terms, o.knots);
    ProgressBar bar("subedit", 1.0, "", a.quiet);
    sub = fit_subedit(s, so, bar.fn());
  }
  write_model(a.output, ours);
  if (!a.subedit.empty()) {
    try {
      write_model(a.subedit, sub);
    } catch (...) {
      std::error_code ec;  // both files or neither
      std::filesystem::remove(a.output, ec);
      throw;
    }
  }

  std::vector<ModelRow> rows{{a.output, &ours, ours.fit.errors}};
  if (!a.subedit.empty()) rows.push_back({a.subedit, &sub, sub.fit.errors});
  const std::size_t orig = original_bytes(s);
  if (a.json) {
    nlohmann::json j = {{"sample", a.sample},
                        {"loss", a.loss},
                        {"sparsity", o.sparsity},
                        {"seed", o.seed},
                        {"seconds", ours.fit.seconds},
                        {"iterations", ours.fit.iterations},
                        {"objective", ours.fit.objective},
                        {"warnings", warnings}};
    for (const auto& r : rows) j["models"].push_back(model_json(r, orig, false));
    if (!a.subedit.empty()) j["subedit_seconds"] = sub.fit.seconds;
    std::puts(j.dump(2).c_str());
    return;
  }
  fmt::print("fitted {} ({}x{} points, R = {}): T = {}, loss {}, c_sparse {}, seed {}\n", a.sample, s.width(),
             s.height(), s.radius(), o.terms, a.loss, o.sparsity, o.seed);
  fmt::print("iterations R/G/B {}/{}/{}, {:.1f} s", ours.fit.iterations[0], ours.fit.iterations[1],
             ours.fit.iterations[2], ours.fit.seconds);
  if (!a.subedit.empty()) fmt::print("; SubEdit {} samples, {:.1f} s", sub.knot_count(), sub.fit.seconds);
  fmt::print("\n");
  print_table(rows, orig, false);
}

}  // namespace

void add_fit_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("fit", "Fit our model (isotropic term + windowed NMF) to a sample atlas");
  auto a = std::make_shared<FitArgs>();
  cmd->add_option("sample", a->sample, "Sample atlas (.exr)")->required();
  cmd->add_option("-o,--output", a->output, "Model file to write (.exr)")->required();
  cmd->add_option("-t,--terms", a->fit.terms, "NMF terms T")->required()->check(CLI::Range(1, kMaxTerms));
  cmd->add_option("--iterations", a->fit.max_iterations, "Iteration cap per channel")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--tolerance", a->fit.tolerance, "Stop at this relative objective change per iteration")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--sparsity", a->fit.sparsity, "c_sparse, subtracted from the residual P/G (paper: 0.01-0.2)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.99));
  cmd->add_option("--loss", a->loss, "gkl (G-weighted KL, default) or residual (the paper's rule)")
      ->capture_default_str()
      ->check(CLI::IsMember({"gkl", "residual"}));
  cmd->add_option("--seed", a->fit.seed, "Seed of the initial factors")->capture_default_str();
  cmd->add_option("--overrelaxation", a->fit.overrelaxation,
                  "Step exponent omega of the multiplicative updates (1 = plain MU; D is checked)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 2.0));
  cmd->add_option("--refine", a->fit.refine_iterations,
                  "Iterations of the reconstruction-aware refinement of G, F, H after the NMF (0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--extrapolation", a->fit.extrapolation,
                  "First exponent of the factor extrapolation at each objective evaluation (0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 4.0));
  cmd->add_option("--knots", a->fit.knots, "Radial knots of the isotropic term")
      ->capture_default_str()
      ->check(CLI::Range(2, 256));
  cmd->add_option("--subedit", a->subedit, "Also fit the SubEdit baseline and write it here (.exr)");
  cmd->add_option("--subedit-samples", a->subedit_samples,
                  "Radial samples of SubEdit (default: knots + 2 T, the storage of our model)")
      ->check(CLI::Range(2, 512));
  cmd->add_flag("--json", a->json, "Machine-readable summary on stdout");
  cmd->add_flag("-q,--quiet", a->quiet, "No progress bar");
  cmd->callback([a] { run_fit(*a); });
}

}  // namespace lucent::cli
