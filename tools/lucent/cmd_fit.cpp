// `lucent fit sample.exr --terms T -o model.exr [--subedit base.exr]`: fits our model (and
// optionally the SubEdit baseline) to a sample atlas and writes model files. Progress on stderr,
// a Table-I summary on stdout (JSON with --json); outputs appear only when everything succeeded.
#include <fmt/core.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#if defined(__linux__)
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

#include "cl/program_cache.hpp"
#include "cl/runtime.hpp"
#include "commands.hpp"
#include "host_peak.hpp"
#include "io/output_guard.hpp"
#include "lucent/error.hpp"
#include "lucent/fit.hpp"
#include "lucent/io.hpp"
#include "lucent/model_io.hpp"
#include "model_report.hpp"
#include "progress_bar.hpp"

namespace lucent::cli {

namespace {

struct FitArgs {
  std::string sample, output, subedit, independent;
  std::string terms;  // a number, or "auto"
  double target_error = 0;
  int max_terms = 64;
  FitOptions fit;
  std::string loss = "gkl";
  int subedit_samples = 0;  // 0: equal storage with our model
  bool json = false, quiet = false, trace = false;
};

/// CLI::NonNegativeNumber would print its upper bound, DBL_MAX, in 309 digits.
std::string non_negative_number(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v >= 0) || !std::isfinite(v))
    return "must be a finite number >= 0, got '" + text + "'";
  return {};
}

// Runs `lucent prepare-fit` for the sample's shape in a child process when the fit's kernels are
// not cached and a disk cache exists to carry them over; true if the child succeeded. Anything
// unusual (no /proc/self/exe, an unreadable header, a failed child) returns false and the fit
// compiles in this process as before, reporting any error itself.
bool prepare_kernels_in_child(const Context& ctx, const std::string& sample, const FitOptions& o, bool quiet) {
#if defined(__linux__)
  if (cl::cache_dir().empty()) return false;
  AtlasHeader h;
  try {
    h = read_atlas_header(sample);
    if (h.radius < 1 || fit_kernels_cached(ctx, h.width, h.height, h.radius, o)) return false;
  } catch (const std::exception&) {
    return false;
  }
  const std::string exe = "/proc/self/exe";
  std::vector<std::string> args = {"lucent",   "prepare-fit",
                                    "--width",  std::to_string(h.width),
                                    "--height", std::to_string(h.height),
                                    "--radius", std::to_string(h.radius),
                                    "--terms",  std::to_string(o.terms),
                                    "--knots",  std::to_string(o.knots),
                                    "--refine", std::to_string(o.refine_iterations)};
  std::vector<char*> argv;
  for (std::string& x : args) argv.push_back(x.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  if (posix_spawn_file_actions_init(&fa) != 0) return false;
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int st = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (st != 0) return false;
  if (!quiet)
    std::fprintf(stderr, "lucent: compiling the fit's kernels for %d x %d, R = %d, T = %d (once; cached)\n",
                 h.width, h.height, h.radius, o.terms);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
#else
  (void)ctx, (void)sample, (void)o, (void)quiet;
  return false;
#endif
}

void run_fit(const FitArgs& a) {
  FitOptions o = a.fit;
  o.loss = nmf_loss_from_string(a.loss);
  // Inputs and outputs first: an output that is the sample or the other output (by file
  // identity), a folder, or in an unwritable folder fails before minutes of fitting. Outputs are
  // staged now (temp files, removed on failure and on SIGINT/SIGTERM) and renamed together at
  // the end, so a failed second write never costs the first, nor a file that existed before.
  OutputSet out;
  out.input(a.sample, "sample");
  out.output(a.output, "-o");
  if (!a.subedit.empty()) out.output(a.subedit, "--subedit");
  out.check();
  const std::string ours_file = out.stage(a.output);
  const std::string sub_file = a.subedit.empty() ? std::string() : out.stage(a.subedit);
  const bool auto_terms = a.terms == "auto";
  if (!auto_terms) {
    std::size_t used = 0;
    int t = 0;
    try {
      t = std::stoi(a.terms, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != a.terms.size() || t < 1 || t > kMaxTerms)
      throw InputError("", "--terms", "expected 1.." + std::to_string(kMaxTerms) + " or 'auto', got '" + a.terms + "'");
    o.terms = t;
  }
  if (!auto_terms && (a.target_error > 0 || !a.independent.empty()))
    throw InputError("", "--target-error / --independent", "only with --terms auto");
  const Context ctx = Context::from_env();
  // Kernels not in the caches yet are compiled in a child process first: the compiler's memory
  // then never shares a process with the sample (docs/fitting.md, memory).
  const bool prepared = !auto_terms && prepare_kernels_in_child(ctx, a.sample, o, a.quiet);
  std::vector<std::string> warnings;
  const Sample s = read_atlas(a.sample, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "lucent: warning: %s\n", w.c_str());
  check_fittable(s, a.sample);
  if (s.radius() < 1)
    throw InputError(a.sample, "attribute lucent.radius",
                     "fitting needs a window radius of at least 1 pixel, this sample has R = 0");

  Sample s2;
  if (!a.independent.empty()) {
    if (a.independent == a.sample) throw InputError(a.independent, "--independent", "is the fitted sample itself");
    s2 = read_atlas(a.independent, &warnings);
    check_fittable(s2, a.independent);
  }
  TermsChoice choice;
  std::vector<FitTracePoint> trace;
  Model ours = [&] {
    ProgressBar bar("fit", 1.0, "", a.quiet);
    if (!auto_terms) return fit_model(ctx, s, o, bar.fn(), a.trace ? &trace : nullptr);
    AutoTermsOptions ao;
    ao.target_error = a.target_error;
    ao.independent = a.independent.empty() ? nullptr : &s2;
    ao.max_terms = a.max_terms;
    choice = fit_auto_terms(ctx, s, o, ao, bar.fn());
    o.terms = choice.terms;
    return std::move(choice.model);
  }();
  Model sub;
  if (!a.subedit.empty()) {
    SubEditOptions so;
    so.samples = a.subedit_samples > 0 ? a.subedit_samples : subedit_samples_for_equal_storage(o.terms, o.knots);
    ProgressBar bar("subedit", 1.0, "", a.quiet);
    sub = fit_subedit(s, so, bar.fn());
  }
  write_model(ours_file, ours);
  if (!a.subedit.empty()) write_model(sub_file, sub);
  out.commit();  // both files or neither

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
    // The process's peak resident memory against the sample's in memory (issue 10: <= 2x; with
    // --subedit or --terms auto the peak covers those fits too).
    const std::size_t rss = peak_rss_bytes();
    j["sample_bytes"] = s.bytes();
    j["peak_rss_bytes"] = rss;
    j["peak_rss_over_sample"] = s.bytes() > 0 ? double(rss) / double(s.bytes()) : 0.0;
    // Programs this process compiled or loaded; kernels_prepared: compiled by a child first.
    const auto& st = ctx.runtime()->stats();
    j["programs"] = nlohmann::json{
        {"built", st.programs_built}, {"from_cache", st.programs_from_cache}, {"kernels_prepared", prepared}};
    for (const auto& r : rows) j["models"].push_back(model_json(r, orig, false));
    if (!a.subedit.empty()) j["subedit_seconds"] = sub.fit.seconds;
    for (const auto& p : trace)
      j["trace"].push_back(
          {{"channel", p.channel}, {"iteration", p.iteration}, {"seconds", p.seconds}, {"objective", p.objective}});
    if (auto_terms) {
      nlohmann::json c = {{"rule", choice.rule}, {"terms", choice.terms}};
      for (const auto& p : choice.curve)
        c["curve"].push_back({{"terms", p.terms},
                              {"l1_avg", p.l1_avg},
                              {"l1_avg_independent", p.l1_avg_independent},
                              {"seconds", p.seconds}});
      j["terms_auto"] = c;
    }
    std::puts(j.dump(2).c_str());
    return;
  }
  if (auto_terms) {
    fmt::print("--terms auto ({}): chose T = {}; the curve it used:\n", choice.rule, choice.terms);
    fmt::print("{:>5} {:>12} {:>18} {:>8}\n", "T", "L1 avg", "L1 avg indep.", "fit s");
    for (const auto& p : choice.curve)
      fmt::print("{:>5} {:>12.5f} {:>18} {:>8.1f}\n", p.terms, p.l1_avg,
                 a.independent.empty() ? "-" : fmt::format("{:.5f}", p.l1_avg_independent), p.seconds);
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
  cmd->add_option("-t,--terms", a->terms, "NMF terms T (1..128), or 'auto' with --target-error or --independent")
      ->required();
  cmd->add_option("--target-error", a->target_error,
                  "With --terms auto: the smallest T whose average L1 error is at most this")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--independent", a->independent,
                  "With --terms auto: a second acquisition (other seed); T where its error stops improving");
  cmd->add_option("--max-terms", a->max_terms, "With --terms auto: the largest T tried")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxTerms));
  cmd->add_option("--iterations", a->fit.max_iterations, "Iteration cap per channel")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--tolerance", a->fit.tolerance, "Stop at this relative objective change per iteration")
      ->capture_default_str()
      ->check(non_negative_number);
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
  cmd->add_option("--objective-every", a->fit.objective_every,
                  "Evaluate D (stopping rule, undo of rising steps, extrapolation) every N iterations")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--refine", a->fit.refine_iterations,
                  "Iterations of the reconstruction-aware refinement of G, F, H after the NMF (0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--refine-overrelaxation", a->fit.refine_overrelaxation,
                  "First step exponent of the refinement (1 = plain MM steps; the objective is checked)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3.0));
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
  cmd->add_flag("--trace", a->trace, "With --json: every objective evaluation (channel, iteration, seconds, D)");
  cmd->add_flag("-q,--quiet", a->quiet, "No progress bar");
  cmd->callback([a] { run_fit(*a); });

  // Internal: what `fit` runs in a child process (prepare_kernels_in_child). Hidden from --help.
  auto* prep = app.add_subcommand("prepare-fit", "");
  prep->group("");
  auto p = std::make_shared<FitOptions>();
  auto shape = std::make_shared<std::array<int, 3>>();
  prep->add_option("--width", (*shape)[0])->required()->check(CLI::Range(1, 1 << 20));
  prep->add_option("--height", (*shape)[1])->required()->check(CLI::Range(1, 1 << 20));
  prep->add_option("--radius", (*shape)[2])->required()->check(CLI::Range(1, kMaxRadius));
  prep->add_option("--terms", p->terms)->required()->check(CLI::Range(1, kMaxTerms));
  prep->add_option("--knots", p->knots)->check(CLI::Range(2, 256));
  prep->add_option("--refine", p->refine_iterations)->check(CLI::Range(0, 100000));
  prep->callback([p, shape] {
    const Context ctx = Context::from_env();
    prepare_fit_kernels(ctx, (*shape)[0], (*shape)[1], (*shape)[2], *p);
  });
}

}  // namespace lucent::cli
