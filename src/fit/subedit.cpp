// The SubEdit baseline (Song et al. 2009; paper §III-B): R_d(xi, xo) ~ sqrt(P_xi(r) P_xo(r)), fitted
// by its own least squares. With u_x = sqrt(P_x) piecewise linear on the knots the model is
// u_xi(r) u_xo(r), linear in u_xi for fixed neighbours: alternating NNLS (block Gauss-Seidel over
// points, each block an exact NNLS solve, so the squared error never grows except for the d = 0 term).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "fit/nnls.hpp"
#include "fit/profile.hpp"
#include "lucent/error.hpp"
#include "lucent/fit.hpp"

namespace lucent {

namespace {

double interp(const float* v, const RadialKnots::Hat& h) {
  return double(h.w0) * v[h.s] + double(h.w1) * v[h.s + 1];
}

// One Gauss-Seidel sweep over the points of one channel; u is [i][s] (updated in place).
// Returns the squared error of the profiles before each point's update. The normal equations of a
// point are tridiagonal (each entry touches the knots s and s + 1 of its hat): a banded NNLS.
double sweep(const fit::NmfLayout& lay, const std::vector<float>& P, const std::vector<RadialKnots::Hat>& hats, int S,
             std::vector<float>& u) {
  const Window win = lay.window();
  const int centre = win.index(0, 0);
  const std::size_t n = static_cast<std::size_t>(S);
  std::vector<double> diag(n), off(n), b(n), prev(n), v(n);
  fit::TridiagonalNnls nnls;
  double sse = 0;
  for (int y = 0; y < lay.H; ++y)
    for (int x = 0; x < lay.W; ++x) {
      float* ui = u.data() + (std::size_t(y) * lay.W + x) * S;
      std::fill(diag.begin(), diag.end(), 0.0);
      std::fill(off.begin(), off.end(), 0.0);
      std::fill(b.begin(), b.end(), 0.0);
      for (int dy = std::max(-lay.R, -y); dy <= std::min(lay.R, lay.H - 1 - y); ++dy)
        for (int dx = std::max(-lay.R, -x); dx <= std::min(lay.R, lay.W - 1 - x); ++dx) {
          const int k = win.index(dx, dy);
          const RadialKnots::Hat& h = hats[k];
          if (h.w0 == 0 && h.w1 == 0) continue;
          // At d = 0 the model is u_i(0)^2: linearised around the current u_i (a fixed point is exact).
          const double uo =
              k == centre ? interp(ui, h) : interp(u.data() + (std::size_t(y + dy) * lay.W + x + dx) * S, h);
          const double p = P[lay.entry(x, y, k)];
          const double a0 = h.w0 * uo, a1 = h.w1 * uo;
          const double e = p - interp(ui, h) * uo;
          sse += e * e;
          diag[h.s] += a0 * a0;
          diag[h.s + 1] += a1 * a1;
          off[h.s] += a0 * a1;
          b[h.s] += a0 * p;
          b[h.s + 1] += a1 * p;
        }
      for (int s = 0; s < S; ++s) prev[s] = ui[s];
      nnls.solve(S, diag.data(), off.data(), b.data(), v.data(), prev.data());
      for (int s = 0; s < S; ++s) ui[s] = static_cast<float>(v[s]);
    }
  return sse;
}

std::string status(int c, int sweep_no, double sse) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%c sweep %d sse %.6e", "RGB"[c], sweep_no, sse);
  return buf;
}

}  // namespace

Model fit_subedit(const Sample& sample, const SubEditOptions& o, const ProgressFn& progress) {
  if (o.samples < 2 || o.samples > 512)
    throw InputError("", "--subedit-samples", "SubEdit needs 2..512 radial samples, got " + std::to_string(o.samples));
  if (o.sweeps < 0) throw InputError("", "--subedit-sweeps", "the sweep count must be >= 0");
  check_fittable(sample);
  const auto start = std::chrono::steady_clock::now();
  Model m(ModelKind::SubEdit, sample.width(), sample.height(), sample.radius(), sample.pitch_mm(),
          RadialKnots::for_window(o.samples, std::max(sample.radius(), 1)), 0);
  const fit::NmfLayout lay(sample.width(), sample.height(), sample.radius(), 0);
  const int S = m.knot_count();
  const auto hats = fit::window_hats(lay.window(), m.knots());
  for (int c = 0; c < kChannels; ++c) {
    const std::vector<float> P = fit::symmetric_profiles(sample, c, lay);
    // Start from each point's own isotropic fit: u = sqrt(P_x(r)).
    std::vector<float> u = fit::fit_isotropic(lay, P, m.knots());
    for (float& v : u) v = std::sqrt(v);
    double prev = 0;
    int n = 0;
    for (n = 1; n <= o.sweeps; ++n) {
      const double sse = sweep(lay, P, hats, S, u);
      if (progress) progress((c + double(n) / std::max(o.sweeps, 1)) / kChannels, status(c, n, sse));
      if (n > 1 && std::fabs(prev - sse) <= o.tolerance * prev) break;
      prev = sse;
    }
    m.fit.iterations[c] = std::min(n, o.sweeps);
    m.fit.objective[c] = prev;
    float* iso = m.iso(c, 0);
    for (std::size_t v = 0; v < u.size(); ++v) iso[v] = u[v] * u[v];
  }
  m.fit.loss = "subedit-anls";
  m.fit.max_iterations = o.sweeps;
  m.fit.tolerance = o.tolerance;
  fit::finish_fit(m, sample, start, o.compute_errors, progress);
  return m;
}

}  // namespace lucent
