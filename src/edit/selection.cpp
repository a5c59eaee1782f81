// Soft selection (paper §IV, eq. 5): the appearance distance of every point to the nearest seed
// from its radial profile, F row and H column, and the propagation weight linear in the
// normalised distance; and selections from mask images.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "edit/parallel.hpp"
#include "edit/profiles.hpp"
#include "lucent/edit.hpp"
#include "lucent/error.hpp"

namespace lucent {

namespace {

// Gauss-Legendre nodes/weights on [0, 1], 3 points: exact for polynomials of degree 5, i.e. for
// (G_x - G_y)^2 r on one knot segment (degree 3 for ours, 5 for SubEdit's squared hats).
constexpr double kGLu[3] = {0.1127016653792583, 0.5, 0.8872983346207417};
constexpr double kGLw[3] = {0.2777777777777778, 0.4444444444444444, 0.2777777777777778};

// Quadrature of int_0^{R sqrt 2} (.)^2 r dr with r in mm: nodes (pixels) and weights (mm^2), on
// each knot segment split in two (so range-edited profiles, whose knots move, stay well resolved).
struct RadialQuadrature {
  std::vector<double> r, w;
  RadialQuadrature(const RadialKnots& knots, double r_max_px, double pitch) {
    std::vector<double> edges;
    for (int s = 0; s < knots.size(); ++s)
      if (knots.radius(s) < r_max_px) edges.push_back(knots.radius(s));
    edges.push_back(r_max_px);
    for (std::size_t e = 0; e + 1 < edges.size(); ++e)
      for (int q = 0; q < 2; ++q) {
        const double a = edges[e] + (edges[e + 1] - edges[e]) * q / 2,
                     b = edges[e] + (edges[e + 1] - edges[e]) * (q + 1) / 2;
        for (int g = 0; g < 3; ++g) {
          const double rr = a + (b - a) * kGLu[g];
          r.push_back(rr);
          w.push_back(kGLw[g] * (b - a) * rr * pitch * pitch);  // r dr in mm^2
        }
      }
  }
};

// sqrt(w_q) G'_x(r_q) per point, channel and node: the radial term of eq. 5 is then a Euclidean
// distance. G' includes the edit maps, a / s^2 G(r / s): the selection sees the current appearance.
std::vector<float> radial_vectors(const Model& m, const RadialQuadrature& quad) {
  const int N = m.points(), Q = static_cast<int>(quad.r.size());
  std::vector<float> g(std::size_t(N) * kChannels * Q);
  // Hats of the nodes at range scale 1 are shared; edited points merge their scaled nodes.
  std::vector<RadialKnots::Hat> hats1(static_cast<std::size_t>(Q));
  edit::hats_sorted(m.knots(), quad.r.data(), Q, hats1.data());
  const bool sub = m.kind() == ModelKind::SubEdit;
  edit::parallel_for(N, 0, [&](int b, int e) {
    std::vector<RadialKnots::Hat> hs(static_cast<std::size_t>(Q));
    std::vector<double> rs(static_cast<std::size_t>(Q));
    for (int i = b; i < e; ++i)
      for (int c = 0; c < kChannels; ++c) {
        const double a = m.edits.albedo(c, i), s = m.edits.range(c, i);
        const RadialKnots::Hat* h = hats1.data();
        if (s != 1.0) {
          for (int q = 0; q < Q; ++q) rs[std::size_t(q)] = quad.r[std::size_t(q)] / s;
          edit::hats_sorted(m.knots(), rs.data(), Q, hs.data());
          h = hs.data();
        }
        const float* v = m.iso(c, i);
        float* gi = g.data() + (std::size_t(i) * kChannels + c) * Q;
        for (int q = 0; q < Q; ++q) {
          // Model::radial: ours interpolates P, SubEdit sqrt P.
          double gv;
          if (sub) {
            const double u = h[q].w0 * std::sqrt(double(v[h[q].s])) + h[q].w1 * std::sqrt(double(v[h[q].s + 1]));
            gv = u * u;
          } else {
            gv = std::max(0.0, double(h[q].w0) * v[h[q].s] + double(h[q].w1) * v[h[q].s + 1]);
          }
          gi[q] = static_cast<float>(std::sqrt(quad.w[std::size_t(q)]) * a / (s * s) * gv);
        }
      }
  });
  return g;
}

void check_options(const Model& m, const SoftSelectOptions& o) {
  if (o.seeds.empty()) throw InputError("", "selection.seeds", "a soft selection needs at least one seed");
  for (std::size_t n = 0; n < o.seeds.size(); ++n) {
    const PixelPoint& p = o.seeds[n];
    if (!(p.x >= 0 && p.y >= 0 && p.x < m.width() && p.y < m.height()) || p.x != std::floor(p.x) ||
        p.y != std::floor(p.y))
      throw InputError("", "selection.seeds[" + std::to_string(n) + "]",
                       "seed (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ") is not a pixel of the " +
                           std::to_string(m.width()) + "x" + std::to_string(m.height()) + " sample");
  }
  if (!(o.alpha >= 0) || !(o.beta >= 0) || !std::isfinite(o.alpha) || !std::isfinite(o.beta))
    throw InputError("", "selection.alpha", "alpha and beta must be finite and >= 0");
  if (!(o.falloff > 0 && o.falloff <= 1)) throw InputError("", "selection.falloff", "the falloff must lie in (0, 1]");
}

}  // namespace

AppearanceDistance appearance_distance(const Model& m, const SoftSelectOptions& o) {
  check_options(m, o);
  const int N = m.points(), T = m.kind() == ModelKind::Ours ? m.terms() : 0;
  const RadialQuadrature quad(m.knots(), m.radius() * std::sqrt(2.0), m.pitch_mm());
  const int Q = static_cast<int>(quad.r.size());
  const std::vector<float> g = radial_vectors(m, quad);
  AppearanceDistance out;
  out.d2.assign(std::size_t(N), std::numeric_limits<double>::infinity());
  out.g.assign(std::size_t(N), 0);
  out.f.assign(std::size_t(N), 0);
  out.h.assign(std::size_t(N), 0);
  // Raw terms per seed, then the normalisers (means over the sample and the seeds), then the
  // nearest seed per point.
  const std::size_t S = o.seeds.size();
  std::vector<double> tg(S * N), tf(S * N), th(S * N);
  for (std::size_t n = 0; n < S; ++n) {
    const int sidx = static_cast<int>(o.seeds[n].y) * m.width() + static_cast<int>(o.seeds[n].x);
    edit::parallel_for(N, 0, [&](int b, int e) {
      for (int i = b; i < e; ++i) {
        double dg = 0, df = 0, dh = 0;
        const float* gi = g.data() + std::size_t(i) * kChannels * Q;
        const float* gs = g.data() + std::size_t(sidx) * kChannels * Q;
        for (int q = 0; q < kChannels * Q; ++q) dg += double(gi[q] - gs[q]) * (gi[q] - gs[q]);
        for (int c = 0; c < kChannels && T > 0; ++c) {
          const Factors& f = m.factors(c);
          for (int t = 0; t < T; ++t) {
            const double a = double(f.f(i, t)) - f.f(sidx, t), h = double(f.h(t, i)) - f.h(t, sidx);
            df += a * a;
            dh += h * h;
          }
        }
        tg[n * N + std::size_t(i)] = dg;
        tf[n * N + std::size_t(i)] = df;
        th[n * N + std::size_t(i)] = dh;
      }
    });
  }
  if (o.normalize) {
    auto mean = [&](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x;
      s /= double(v.size());
      return s > 0 ? s : 1.0;  // a term that is zero everywhere stays zero
    };
    out.g_mean = mean(tg);
    out.f_mean = mean(tf);
    out.h_mean = mean(th);
  }
  for (std::size_t n = 0; n < S; ++n)
    for (int i = 0; i < N; ++i) {
      const std::size_t at = n * N + std::size_t(i);
      const double d2 = tg[at] / out.g_mean + o.alpha * tf[at] / out.f_mean + o.beta * th[at] / out.h_mean;  // eq. 5
      if (d2 < out.d2[std::size_t(i)]) {
        out.d2[std::size_t(i)] = d2;
        out.g[std::size_t(i)] = tg[at];
        out.f[std::size_t(i)] = tf[at];
        out.h[std::size_t(i)] = th[at];
      }
    }
  return out;
}

Selection soft_selection(const Model& m, const SoftSelectOptions& o) {
  const AppearanceDistance d = appearance_distance(m, o);
  double dmax = 0;
  for (double v : d.d2) dmax = std::max(dmax, std::sqrt(v));
  Selection sel;
  sel.weight.assign(d.d2.size(), 1.0f);
  if (!(dmax > 0)) return sel;  // every point looks like the seed
  for (std::size_t i = 0; i < d.d2.size(); ++i) {
    // Paper §IV: linear interpolation with the normalised difference as the weight.
    const double dn = std::sqrt(d.d2[i]) / dmax;
    sel.weight[i] = static_cast<float>(std::max(0.0, 1.0 - dn / o.falloff));
  }
  return sel;
}

Selection mask_selection(const std::vector<float>& values, int width, int height, const std::string& source) {
  if (values.size() != std::size_t(width) * std::size_t(height))
    throw InputError(source, "",
                     "mask holds " + std::to_string(values.size()) + " pixels, expected " + std::to_string(width) +
                         "x" + std::to_string(height));
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!(values[i] >= 0.0f && values[i] <= 1.0f))
      throw InputError(
          source,
          "pixel (" + std::to_string(i % std::size_t(width)) + ", " + std::to_string(i / std::size_t(width)) + ")",
          "mask value " + std::to_string(values[i]) + " is not in [0, 1]");
  Selection s;
  s.weight = values;
  return s;
}

}  // namespace lucent
