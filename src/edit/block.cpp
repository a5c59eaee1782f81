// The light-blocking stroke (paper §IV: "add a sudden drop in the feature texture would cause a
// light-blocking effect"). A drop painted into H alone only darkens the exits on the stroke; to
// block transport *across* it the factorisation must tell the two sides apart. The exact method
// does so with two more copies of the basis (labels A, B near the stroke, N elsewhere):
//   F_N = [f, 0, 0]   F_A = [0, f, 0]            F_B = [0, 0, f]
//   H_N = [h, h, h]   H_A = [h, h, (1-s) h]      H_B = [h, (1-s) h, h]
// so F_p . H_q = f_p . h_q (1 - s [p, q on opposite sides]) exactly. The refit method
// (block_refit.cpp) keeps T.
#include <cmath>
#include <string>

#include "edit/editor_impl.hpp"
#include "edit/stroke.hpp"
#include "lucent/error.hpp"

namespace lucent::edit {

EditReport block_refit(Session& s, const StrokeEdit& e, const Selection& sel);

namespace {

EditReport block_exact(Session& s, const StrokeEdit& e, const Selection& sel) {
  const Stroke st(e.points, e.width);
  const int T = s.m.terms(), W = s.m.width();
  const double reach = s.m.radius() * std::sqrt(2.0) + 0.5 * e.width;  // farther points have no partner across
  std::vector<signed char> side(static_cast<std::size_t>(s.m.points()), 0);
  std::vector<float> keep(static_cast<std::size_t>(s.m.points()), 1.0f),
      band(static_cast<std::size_t>(s.m.points()), 1.0f);
  EditReport r;
  r.op = "block";
  for (int i = 0; i < s.m.points(); ++i) {
    const float w = sel.at(i);
    if (!(w > 0)) continue;
    const PixelPoint p{double(i % W), double(i / W)};
    const double d = st.distance(p);
    if (d > reach) continue;
    side[std::size_t(i)] = static_cast<signed char>(st.side(p));
    keep[std::size_t(i)] = static_cast<float>(1.0 - e.strength * w);
    if (d < 0.5 * e.width) band[std::size_t(i)] = keep[std::size_t(i)];  // on the drop itself
    if (side[std::size_t(i)] != 0 || band[std::size_t(i)] != 1.0f) ++r.selected;
  }
  if (r.selected == 0) {
    r.warnings.push_back("no selected point lies within a window of the stroke: nothing to block");
    return r;
  }
  Model out = with_terms(s.m, 3 * T);
  for (int c = 0; c < kChannels; ++c) {
    const Factors& f0 = s.m.factors(c);
    Factors& f = out.factors(c);
    for (int i = 0; i < s.m.points(); ++i) {
      const int sd = side[std::size_t(i)];
      const float k = keep[std::size_t(i)], b = band[std::size_t(i)];
      for (int t = 0; t < T; ++t) {
        const float fv = b == 1.0f ? f0.f(i, t) : b * f0.f(i, t), hv = b == 1.0f ? f0.h(t, i) : b * f0.h(t, i);
        f.f(i, t) = sd == 0 ? fv : 0.0f;
        f.f(i, T + t) = sd > 0 ? fv : 0.0f;
        f.f(i, 2 * T + t) = sd < 0 ? fv : 0.0f;
        f.h(t, i) = hv;
        f.h(T + t, i) = sd < 0 ? k * hv : hv;
        f.h(2 * T + t, i) = sd > 0 ? k * hv : hv;
      }
    }
  }
  s.m = std::move(out);
  // f_i . h_{i+d} changed only for labelled points (their F row moved to a side's copy) and next to
  // the band (its H is scaled), i.e. within `reach`: only those rows are recomputed. The albedo
  // drops by the blocked share: block absorbs, it is not renormalised.
  std::vector<int> touched;
  for (int i = 0; i < s.m.points(); ++i)
    if (st.distance({double(i % W), double(i / W)}) <= reach) touched.push_back(i);
  s.refresh_points(touched);
  return r;
}

}  // namespace

EditReport block(Session& s, const StrokeEdit& e, const Selection& sel) {
  require_factors(s.m, "block");
  if (!(e.strength >= 0 && e.strength <= 1))
    throw InputError("", "block.strength", "the strength must lie in [0, 1], got " + std::to_string(e.strength));
  if (e.sweeps < 0 || e.sweeps > 1000) throw InputError("", "block.sweeps", "sweeps must lie in 0..1000");
  const Stroke check(e.points, e.width);  // validates the polyline before anything changes
  check_selection(sel, s.m);
  if (e.method == BlockMethod::Exact && 3 * s.m.terms() > 4096)
    throw InputError("", "block",
                     "the exact method triples T (" + std::to_string(s.m.terms()) +
                         " terms): above the file format's 4096; use method refit");
  if (e.strength == 0) {
    EditReport r;
    r.op = "block";
    return r;  // identity
  }
  return e.method == BlockMethod::Exact ? block_exact(s, e, sel) : block_refit(s, e, sel);
}

}  // namespace lucent::edit
