// run_nmf(): the iteration loop of one channel's windowed NMF (see nmf_driver.hpp): D is evaluated
// every `objective_every` iterations (its log per entry costs a third of an iteration); at each
// evaluation the factors are normalised, the stopping test runs, and a step that made D rise is
// undone; after an accepted evaluation the factors are extrapolated along their last steps.
#include "fit/nmf_driver.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "fit/parallel.hpp"

namespace lucent::fit {

namespace {

std::string status(int c, int it, double obj) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%c it %d obj %.6e", "RGB"[c], it, obj);
  return buf;
}

// Geometric extrapolation of the factors from the previous accepted state `old` to `cur`:
// log X <- log X + beta (log X - log X_old), i.e. X (X / X_old)^beta, which keeps X >= 0 and
// continues the multiplicative steps along their own direction. Zeros stay zero.
// One pow per factor value: on the host threads (single-threaded it was 6 ms per evaluation at
// T = 16 on 108 x 108, a third of an NMF iteration).
// `old` is overwritten with the extrapolation of `cur`.
void extrapolate_into(std::vector<float>& old, const std::vector<float>& cur, double beta) {
  parallel_ranges(cur.size(), host_threads(), [&](std::size_t b, std::size_t e, int) {
    for (std::size_t n = b; n < e; ++n) {
      float x = cur[n];
      if (x > 0 && old[n] > 0) {
        const double r = std::pow(double(x) / old[n], beta);
        x = static_cast<float>(x * std::min(std::max(r, 1e-3), 1e3));
      }
      old[n] = x;
    }
  });
}

}  // namespace

NmfRunResult run_nmf(NmfSolver& solver, const FitOptions& o, int c, const ProgressFn& progress,
                     std::vector<FitTracePoint>* trace, std::chrono::steady_clock::time_point trace_start) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const auto since = [](clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); };
  NmfRunResult res;
  constexpr double kBetaMax = 4.0;
  double omega = o.overrelaxation;
  double beta = o.extrapolation;
  solver.set_overrelaxation(omega);
  solver.normalize();
  double prev = solver.objective();
  if (trace) trace->push_back({c, 0, since(trace_start), prev});
  std::vector<float> F_ok, H_ok, F, H;  // F_ok, H_ok: the factors of the last accepted evaluation
  bool have_step = false;               // an accepted evaluation after the start: a direction to extrapolate
  const bool keep = omega != 1.0 || beta > 0;
  if (keep) solver.get_factors(F_ok, H_ok);
  int prev_it = 0;
  const int every = std::max(1, o.objective_every);
  for (int it = 1; it <= o.max_iterations; ++it) {
    const bool check = it % every == 0 || it == o.max_iterations;
    const double d = solver.iterate(check);
    res.iterations = it;
    if (!check) continue;
    if (keep && d > prev * (1 + 1e-6)) {
      // The over-relaxed steps since the last evaluation made D rise: undo them, step plainly.
      solver.set_factors(F_ok, H_ok);
      omega = 1.0;
      solver.set_overrelaxation(omega);
      ++res.rejected;
      continue;
    }
    // §III-C's normalisation; the updates commute with it, so once per evaluation suffices.
    solver.get_factors(F, H);
    NmfSolver::normalize(solver.layout(), F, H);
    double dn = d;
    if (beta > 0 && have_step) {
      // The extrapolated factors are written over F_ok, H_ok, which this evaluation replaces
      // either way (one host copy of the factors fewer).
      extrapolate_into(F_ok, F, beta);
      extrapolate_into(H_ok, H, beta);
      solver.set_factors(F_ok, H_ok);
      const double de = solver.objective();
      if (de < d) {
        dn = de;
        F.swap(F_ok);
        H.swap(H_ok);
        beta = std::min(beta * 1.5, kBetaMax);
      } else {
        solver.set_factors(F, H);
        beta = std::max(beta / 2, 0.05);
        ++res.rejected;
      }
    } else {
      solver.set_factors(F, H);
    }
    if (trace) trace->push_back({c, it, since(trace_start), dn});
    if (progress) progress((c + double(it) / o.max_iterations) / kChannels, status(c, it, dn));
    const double change = (prev - dn) / std::max(std::fabs(prev), 1e-300) / (it - prev_it);
    prev = dn;
    prev_it = it;
    if (keep) {
      F_ok = std::move(F);  // F, H are read again from the device at the next evaluation
      H_ok = std::move(H);
      have_step = true;
    }
    // MU never increases D in exact arithmetic; a tiny increase is float32 rounding: settled too.
    if (std::fabs(change) < o.tolerance) break;
  }
  res.objective = solver.objective();
  res.seconds = since(start);
  return res;
}

}  // namespace lucent::fit
