// The block criterion of issue 7, measured on two models: the mean ratio R^'/R^ over window pairs
// whose segment crosses the stroke, and the mean |R^'/R^ - 1| over pairs that stay clear of it.
// Pairs with neither end near the stroke are unchanged by construction (their F rows and the H
// columns their profiles read are not refitted); they are counted without being evaluated.
#include <cmath>
#include <string>
#include <vector>

#include "edit/parallel.hpp"
#include "edit/stroke.hpp"
#include "lucent/edit.hpp"
#include "lucent/error.hpp"

namespace lucent {

namespace {

struct Acc {
  std::size_t cross = 0, clear = 0, clear_near = 0;
  double ratio = 0, change = 0, change_near = 0, max_near = 0, e_before = 0, e_after = 0;
};

// What the pairs of one entry point need.
struct Pairs {
  const Model &before, &after;
  const edit::Stroke& st;
  const StrokeEdit& stroke;
  double clearance, floor;
  const std::vector<char>&near, &in_zone;
  const std::vector<double>& peak;
};

// Classifies and scores the window pairs of entry point i.
void measure_point(const Pairs& P, int i, Acc& a) {
  const Model& before = P.before;
  const int W = before.width(), H = before.height();
  const Window win = before.window();
  const int x = i % W, y = i / W;
  for (int k = 0; k < win.size(); ++k) {
    const int xo = x + win.dx(k), yo = y + win.dy(k);
    if (xo < 0 || yo < 0 || xo >= W || yo >= H) continue;
    const int o = yo * W + xo;
    const PixelPoint pi{double(x), double(y)}, po{double(xo), double(yo)};
    const bool evaluate = P.in_zone[std::size_t(i)];
    if (!evaluate) {  // unchanged: a clear pair with ratio 1 in every channel
      a.clear += kChannels;
      continue;
    }
    const bool crossing = P.st.crosses(pi, po);
    const bool clear = !crossing && P.st.segment_distance(pi, po) >= P.clearance + 0.5 * P.stroke.width;
    if (!crossing && !clear) continue;
    const bool is_near = P.near[std::size_t(i)] || P.near[std::size_t(o)];
    for (int c = 0; c < kChannels; ++c) {
      const double r0 = before.rd(c, i, win.dx(k), win.dy(k));
      if (!(r0 > 0) || r0 < P.floor * P.peak[std::size_t(i) * kChannels + c]) continue;
      const double r1 = P.after.rd(c, i, win.dx(k), win.dy(k)), q = r1 / r0;
      if (crossing) {
        ++a.cross;
        a.ratio += q;
        a.e_before += r0;
        a.e_after += r1;
      } else {
        ++a.clear;
        a.change += std::fabs(q - 1);
        if (is_near) {
          ++a.clear_near;
          a.change_near += std::fabs(q - 1);
          a.max_near = std::max(a.max_near, std::fabs(q - 1));
        }
      }
    }
  }
}

}  // namespace

BlockMeasure measure_block(const Model& before, const Model& after, const StrokeEdit& stroke, double clearance,
                           double floor) {
  if (before.width() != after.width() || before.height() != after.height() || before.radius() != after.radius())
    throw InputError("", "", "measure_block: the two models differ in geometry");
  const edit::Stroke st(stroke.points, stroke.width);
  const int W = before.width(), N = before.points(), R = before.radius();
  const Window win = before.window();
  const double reach = R * std::sqrt(2.0) + 0.5 * stroke.width;  // the refit region of block()
  // Beyond this (entry point) distance neither profile of a pair reads a refitted F row or H column.
  const double zone = reach + 2 * R * std::sqrt(2.0) + 2;
  std::vector<char> near(static_cast<std::size_t>(N)), in_zone(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) {
    const double d = st.distance({double(i % W), double(i / W)});
    near[std::size_t(i)] = d <= reach;
    in_zone[std::size_t(i)] = d <= zone;
  }
  // Largest R^ of each entry point's window per channel (only where pairs are evaluated).
  std::vector<double> peak(std::size_t(N) * kChannels, 0.0);
  edit::parallel_for(N, 0, [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      if (!in_zone[std::size_t(i)]) continue;
      for (int k = 0; k < win.size(); ++k)
        for (int c = 0; c < kChannels; ++c)
          peak[std::size_t(i) * kChannels + c] =
              std::max(peak[std::size_t(i) * kChannels + c], before.rd(c, i, win.dx(k), win.dy(k)));
    }
  });
  const Pairs pairs{before, after, st, stroke, clearance, floor, near, in_zone, peak};
  constexpr int kGrain = 16;  // one accumulator per chunk of points: no sharing between threads
  std::vector<Acc> acc(std::size_t((N + kGrain - 1) / kGrain));
  edit::parallel_for(
      N, 0,
      [&](int b, int e) {
        Acc& a = acc[std::size_t(b / kGrain)];
        for (int i = b; i < e; ++i) measure_point(pairs, i, a);
      },
      kGrain);
  BlockMeasure m;
  double ratio = 0, change = 0, change_near = 0, e0 = 0, e1 = 0;
  for (const Acc& a : acc) {
    e0 += a.e_before;
    e1 += a.e_after;
    m.crossing_pairs += a.cross;
    m.clear_pairs += a.clear;
    m.clear_near_pairs += a.clear_near;
    ratio += a.ratio;
    change += a.change;
    change_near += a.change_near;
    m.clear_near_max_change = std::max(m.clear_near_max_change, a.max_near);
  }
  m.crossing_mean_ratio = m.crossing_pairs ? ratio / double(m.crossing_pairs) : 0;
  m.crossing_energy_ratio = e0 > 0 ? e1 / e0 : 0;
  m.clear_mean_change = m.clear_pairs ? change / double(m.clear_pairs) : 0;
  m.clear_near_mean_change = m.clear_near_pairs ? change_near / double(m.clear_near_pairs) : 0;
  return m;
}

}  // namespace lucent
