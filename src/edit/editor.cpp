// The Editor session (paper §IV, DESIGN §1.4): the reparameterization maps A_x, mu_x (eq. 4), the
// non-destructive albedo and range edits in the model's edit maps (P'(d) = a/s^2 P(d/s)) with the
// albedo renormalised after every range change, and reset.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "edit/editor_impl.hpp"
#include "edit/parallel.hpp"
#include "lucent/error.hpp"

namespace lucent {

namespace edit {

namespace {
const char* const kRGB[kChannels] = {"R", "G", "B"};
}

Session::Session(Model model, const EditorOptions& options) : m(std::move(model)), opt(options) {
  opt.threads = thread_count(opt.threads);
  m.validate();
  maps.width = m.width();
  maps.height = m.height();
  rebuild_all();
}

bool Session::use_cache() const {
  if (m.kind() == ModelKind::SubEdit || m.terms() == 0) return false;
  const double bytes = double(m.points()) * m.window().size() * kChannels * sizeof(float);
  return bytes <= double(opt.cache_bytes);
}

void Session::rebuild(int c) {
  prof[std::size_t(c)].reset();  // free the old cache before building the new one
  prof[std::size_t(c)] = std::make_unique<ChannelProfiles>(m, c, use_cache(), opt.threads);
  const int N = m.points();
  sum[std::size_t(c)].assign(std::size_t(N), 0.0);
  first[std::size_t(c)].assign(std::size_t(N), 0.0);
  maps.albedo[std::size_t(c)].assign(std::size_t(N), 0.0);
  maps.range_mm[std::size_t(c)].assign(std::size_t(N), 0.0);
  std::vector<int> all(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) all[std::size_t(i)] = i;
  resum(c, all);
}

void Session::rebuild_all() {
  for (int c = 0; c < kChannels; ++c) rebuild(c);
}

void Session::resum(int c, const std::vector<int>& points) {
  const ChannelProfiles& p = *prof[std::size_t(c)];
  parallel_for(static_cast<int>(points.size()), opt.threads, [&](int b, int e) {
    ChannelProfiles::Scratch w = p.scratch();
    for (int n = b; n < e; ++n) {
      const int i = points[std::size_t(n)];
      const ChannelProfiles::Sums s = p.sums(i, m.edits.range(c, i), w);
      sum[std::size_t(c)][std::size_t(i)] = s.sum;
      first[std::size_t(c)][std::size_t(i)] = s.first;
      refresh(c, i);
    }
  });
}

void Session::resum3(const std::vector<int>& points) {
  const std::array<const ChannelProfiles*, kChannels> p = {prof[0].get(), prof[1].get(), prof[2].get()};
  parallel_for(static_cast<int>(points.size()), opt.threads, [&](int b, int e) {
    std::array<ChannelProfiles::Scratch, kChannels> w = {p[0]->scratch(), p[1]->scratch(), p[2]->scratch()};
    std::array<ChannelProfiles::Sums, kChannels> out;
    for (int n = b; n < e; ++n) {
      const int i = points[std::size_t(n)];
      const float s0 = m.edits.range(0, i);
      if (s0 == m.edits.range(1, i) && s0 == m.edits.range(2, i)) {
        ChannelProfiles::sums3(p, i, s0, w, out);
      } else {
        for (int c = 0; c < kChannels; ++c)
          out[std::size_t(c)] = p[std::size_t(c)]->sums(i, m.edits.range(c, i), w[std::size_t(c)]);
      }
      for (int c = 0; c < kChannels; ++c) {
        sum[std::size_t(c)][std::size_t(i)] = out[std::size_t(c)].sum;
        first[std::size_t(c)][std::size_t(i)] = out[std::size_t(c)].first;
        refresh(c, i);
      }
    }
  });
}

void Session::refresh_points(const std::vector<int>& points) {
  for (int c = 0; c < kChannels; ++c) {
    prof[std::size_t(c)]->refresh(points, opt.threads);
    resum(c, points);
  }
}

std::vector<int> Session::dilate(const std::vector<int>& points) const {
  const int W = m.width(), H = m.height(), R = m.radius();
  std::vector<char> mark(static_cast<std::size_t>(m.points()), 0);
  for (int p : points) {
    const int x = p % W, y = p / W;
    for (int yy = std::max(0, y - R); yy <= std::min(H - 1, y + R); ++yy)
      for (int xx = std::max(0, x - R); xx <= std::min(W - 1, x + R); ++xx) mark[std::size_t(yy) * W + xx] = 1;
  }
  std::vector<int> out;
  for (int i = 0; i < m.points(); ++i)
    if (mark[std::size_t(i)]) out.push_back(i);
  return out;
}

void Session::refresh(int c, int i) {
  const double s = sum[std::size_t(c)][std::size_t(i)];
  maps.albedo[std::size_t(c)][std::size_t(i)] = double(m.edits.albedo(c, i)) * pitch2() * s;
  maps.range_mm[std::size_t(c)][std::size_t(i)] = s > 0 ? m.pitch_mm() * first[std::size_t(c)][std::size_t(i)] / s : 0;
}

void Session::restore_albedo(const std::array<std::vector<double>, kChannels>& target, const Selection& sel,
                             EditReport& report) {
  int fc = -1, fi = -1;
  double fv = 0;
  const bool factors = m.kind() == ModelKind::Ours && m.terms() > 0;
  for (int c = 0; c < kChannels; ++c) {
    Factors& f = m.factors(c);
    for (int i = 0; i < m.points(); ++i) {
      if (!(sel.at(i) > 0)) continue;
      double want = target[std::size_t(c)][std::size_t(i)];
      if (want > 1.0) {
        if (report.clamped++ == 0) fc = c, fi = i, fv = want;
        want = 1.0;
      }
      const double have = maps.albedo[std::size_t(c)][std::size_t(i)];
      if (!(have > 0) || want == have) continue;
      if (!factors) {  // no F row to scale: the albedo map carries it
        std::vector<float>& a = m.edits.albedo_scale[std::size_t(c)];
        if (a.empty()) a.assign(std::size_t(m.points()), 1.0f);
        a[std::size_t(i)] = static_cast<float>(want / (pitch2() * sum[std::size_t(c)][std::size_t(i)]));
        refresh(c, i);
        continue;
      }
      // Scaling f_x scales P_x alone (h_x enters only the other points' profiles).
      const float k = static_cast<float>(want / have);
      for (int t = 0; t < f.T; ++t) f.f(i, t) *= k;
      prof[std::size_t(c)]->scale_row(i, k);
      sum[std::size_t(c)][std::size_t(i)] *= double(k);
      first[std::size_t(c)][std::size_t(i)] *= double(k);
      refresh(c, i);
    }
  }
  if (report.clamped) report.warnings.push_back(clamp_warning(report.clamped, m, fc, fi, fv));
}

std::vector<int> selected_points(const Selection& sel, int points) {
  std::vector<int> out;
  for (int i = 0; i < points; ++i)
    if (sel.at(i) > 0) out.push_back(i);
  return out;
}

void check_selection(const Selection& sel, const Model& m) {
  if (sel.everything()) return;
  if (sel.weight.size() != std::size_t(m.points()))
    throw InputError("", "selection",
                     "holds " + std::to_string(sel.weight.size()) + " weights but the model has " +
                         std::to_string(m.points()) + " points");
  for (std::size_t i = 0; i < sel.weight.size(); ++i)
    if (!(sel.weight[i] >= 0.0f && sel.weight[i] <= 1.0f))
      throw InputError("", "selection",
                       "weight of point (" + std::to_string(i % std::size_t(m.width())) + ", " +
                           std::to_string(i / std::size_t(m.width())) + ") is " + std::to_string(sel.weight[i]) +
                           ", outside [0, 1]");
}

void require_factors(const Model& m, const char* op) {
  if (m.kind() == ModelKind::SubEdit)
    throw InputError("", op,
                     std::string("a SubEdit model has no F and H textures: '") + op +
                         "' needs a model of kind ours (SubEdit models take albedo and range edits only)");
  if (m.terms() == 0) throw InputError("", op, std::string("the model has no NMF terms: '") + op + "' needs F and H");
}

std::string clamp_warning(std::size_t count, const Model& m, int c, int i, double value) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%zu albedo values above 1 clamped to 1 (first: point (%d, %d) channel %s = %.6g)",
                count, i % m.width(), i / m.width(), kRGB[c < 0 ? 0 : c], value);
  return buf;
}

Model with_terms(const Model& m, int terms) {
  Model out(m.kind(), m.width(), m.height(), m.radius(), m.pitch_mm(), m.knots(), terms);
  out.iso_values() = m.iso_values();
  out.edits = m.edits;
  out.fit = m.fit;
  out.edit_recipe = m.edit_recipe;
  return out;
}

Model drop_unused_terms(const Model& m) {
  std::vector<int> keep;
  for (int t = 0; t < m.terms(); ++t) {
    bool used = false;
    for (int c = 0; c < kChannels && !used; ++c)
      for (int i = 0; i < m.points() && !used; ++i) used = m.factors(c).f(i, t) != 0.0f;
    if (used) keep.push_back(t);
  }
  if (int(keep.size()) == m.terms()) return m;
  Model out = with_terms(m, std::max<int>(1, static_cast<int>(keep.size())));
  for (int c = 0; c < kChannels; ++c)
    for (std::size_t n = 0; n < keep.size(); ++n)
      for (int i = 0; i < m.points(); ++i) {
        out.factors(c).f(i, int(n)) = m.factors(c).f(i, keep[n]);
        out.factors(c).h(int(n), i) = m.factors(c).h(keep[n], i);
      }
  return out;
}

}  // namespace edit

// ---- public API --------------------------------------------------------------------------------

std::size_t Selection::count(int points) const {
  if (weight.empty()) return std::size_t(std::max(points, 0));
  return std::size_t(std::count_if(weight.begin(), weight.end(), [](float w) { return w > 0; }));
}

struct Editor::Impl : edit::Session {
  using Session::Session;
};

Editor::Editor(Model model, const EditorOptions& options) : impl_(std::make_unique<Impl>(std::move(model), options)) {}
Editor::~Editor() = default;
Editor::Editor(Editor&&) noexcept = default;
Editor& Editor::operator=(Editor&&) noexcept = default;

const Model& Editor::model() const {
  return impl_->m;
}
const AppearanceMaps& Editor::maps() const {
  return impl_->maps;
}

void Editor::record(const std::string& step_json) {
  nlohmann::json a = nlohmann::json::array();
  std::string& rec = impl_->m.edit_recipe;
  if (!rec.empty()) {
    try {
      a = nlohmann::json::parse(rec);
    } catch (const nlohmann::json::exception&) {
      a = nlohmann::json::array({{{"op", "unreadable earlier record"}, {"text", rec}}});
    }
    if (!a.is_array()) a = nlohmann::json::array({a});
  }
  try {
    a.push_back(nlohmann::json::parse(step_json));
  } catch (const nlohmann::json::exception& e) {
    throw InputError("", "edit record", std::string("the step is not JSON: ") + e.what());
  }
  // An earlier record read from a file may hold bytes that are not UTF-8: shown as U+FFFD.
  rec = a.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Model Editor::release() {
  Model m = std::move(impl_->m);
  impl_.reset();
  return m;
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// An edit's report with its wall time.
template <class Edit>
EditReport timed(Edit&& edit) {
  const auto t0 = Clock::now();
  EditReport r = edit();
  r.seconds = since(t0);
  return r;
}

std::vector<float>& map_for(std::array<std::vector<float>, kChannels>& maps, int c, int N) {
  if (maps[std::size_t(c)].empty()) maps[std::size_t(c)].assign(std::size_t(N), 1.0f);
  return maps[std::size_t(c)];
}

void check_albedo(const AlbedoEdit& e) {
  for (int c = 0; c < kChannels; ++c) {
    const double v = e.value[std::size_t(c)];
    if (!std::isfinite(v) || v < 0)
      throw InputError("", "albedo", "albedo values must be finite and >= 0, got " + std::to_string(v));
    if (e.mode == AlbedoMode::Set && v > 1)
      throw InputError("", "albedo.set", "an albedo above 1 creates energy: got " + std::to_string(v));
  }
}

}  // namespace

EditReport Editor::albedo(const AlbedoEdit& e, const Selection& sel) {
  const auto t0 = Clock::now();
  check_albedo(e);
  edit::Session& s = *impl_;
  edit::check_selection(sel, s.m);
  EditReport r;
  r.op = "albedo";
  const int N = s.m.points();
  r.selected = sel.count(N);
  if (e.mode == AlbedoMode::Scale && e.value == std::array<double, kChannels>{1, 1, 1}) return r;  // identity
  int fc = -1, fi = -1;
  double fv = 0;
  std::size_t zero = 0;
  for (int c = 0; c < kChannels; ++c) {
    const double v = e.value[std::size_t(c)];
    for (int i = 0; i < N; ++i) {
      const double w = sel.at(i);
      if (!(w > 0)) continue;
      const double A = s.maps.albedo[std::size_t(c)][std::size_t(i)];
      const double target = e.mode == AlbedoMode::Set ? v : A * v;
      double want = A + w * (target - A);
      if (want > 1.0) {
        if (r.clamped++ == 0) fc = c, fi = i, fv = want;
        want = 1.0;
      }
      if (want == A) continue;  // nothing to do: keep the stored scale bit for bit
      const double base = s.pitch2() * s.sum[std::size_t(c)][std::size_t(i)];
      if (!(base > 0)) {
        ++zero;
        continue;
      }
      map_for(s.m.edits.albedo_scale, c, N)[std::size_t(i)] = static_cast<float>(want / base);
      s.refresh(c, i);
    }
  }
  if (r.clamped) r.warnings.push_back(edit::clamp_warning(r.clamped, s.m, fc, fi, fv));
  if (zero)
    r.warnings.push_back(std::to_string(zero) +
                         " selected point/channel profiles are zero: their albedo cannot be set");
  r.seconds = since(t0);
  return r;
}

EditReport Editor::range(const RangeEdit& e, const Selection& sel) {
  const auto t0 = Clock::now();
  for (double f : e.factor)
    if (!(f > 0) || !std::isfinite(f))
      throw InputError("", "range.factor", "the range factor must be finite and > 0, got " + std::to_string(f));
  edit::Session& s = *impl_;
  edit::check_selection(sel, s.m);
  EditReport r;
  r.op = "range";
  const int N = s.m.points();
  r.selected = sel.count(N);
  if (e.factor == std::array<double, kChannels>{1, 1, 1}) return r;  // identity
  // A model holds range scales in [kMinRangeScale, kMaxRangeScale]: refuse before changing anything.
  for (int c = 0; c < kChannels; ++c) {
    const double k = e.factor[std::size_t(c)];
    for (int i = 0; i < N && k != 1.0; ++i) {
      const double w = sel.at(i);
      if (!(w > 0)) continue;
      const float next = static_cast<float>(double(s.m.edits.range(c, i)) * (1 + w * (k - 1)));
      if (next < kMinRangeScale || next > kMaxRangeScale)
        throw InputError("", "range.factor",
                         "would take the range scale of channel " + std::string(edit::kRGB[c]) + " at pixel (" +
                             std::to_string(i % s.m.width()) + ", " + std::to_string(i / s.m.width()) + ") to " +
                             std::to_string(next) + ", outside [1/64, 64]");
    }
  }
  // New scales first; then the sums of every changed point at its new scale (points changed in all
  // three channels in one pass, edit/profiles.hpp sums3), then a_x renormalised so that A_x is
  // what it was (the window truncates and the lattice resamples the profile, so the sum changes
  // with s). Points with w = 0 are not touched.
  std::array<std::vector<int>, kChannels> changed;
  std::array<std::vector<double>, kChannels> keep;
  std::vector<unsigned char> count(std::size_t(N), 0);
  for (int c = 0; c < kChannels; ++c) {
    const double k = e.factor[std::size_t(c)];
    if (k == 1.0) continue;
    std::vector<float>& smap = map_for(s.m.edits.range_scale, c, N);
    for (int i = 0; i < N; ++i) {
      const double w = sel.at(i);
      if (!(w > 0)) continue;
      const float next = static_cast<float>(double(smap[std::size_t(i)]) * (1 + w * (k - 1)));
      if (next == smap[std::size_t(i)]) continue;
      smap[std::size_t(i)] = next;
      changed[std::size_t(c)].push_back(i);
      keep[std::size_t(c)].push_back(s.maps.albedo[std::size_t(c)][std::size_t(i)]);
      ++count[std::size_t(i)];
    }
  }
  std::vector<int> all3;                           // changed in every channel: one pass
  std::array<std::vector<int>, kChannels> single;  // the others, channel by channel
  for (int c = 0; c < kChannels; ++c)
    for (int i : changed[std::size_t(c)]) {
      if (count[std::size_t(i)] != kChannels)
        single[std::size_t(c)].push_back(i);
      else if (c == 0)
        all3.push_back(i);
    }
  s.resum3(all3);
  for (int c = 0; c < kChannels; ++c) s.resum(c, single[std::size_t(c)]);
  for (int c = 0; c < kChannels; ++c) {
    if (changed[std::size_t(c)].empty()) continue;
    std::vector<float>& amap = map_for(s.m.edits.albedo_scale, c, N);
    for (std::size_t n = 0; n < changed[std::size_t(c)].size(); ++n) {
      const int i = changed[std::size_t(c)][n];
      const double base = s.pitch2() * s.sum[std::size_t(c)][std::size_t(i)];
      if (!(base > 0)) continue;
      amap[std::size_t(i)] = static_cast<float>(keep[std::size_t(c)][n] / base);
      s.refresh(c, i);
    }
  }
  r.seconds = since(t0);
  return r;
}

EditReport Editor::reset() {
  const auto t0 = Clock::now();
  edit::Session& s = *impl_;
  EditReport r;
  r.op = "reset";
  r.selected = std::size_t(s.m.points());
  bool any_range = false;
  for (int c = 0; c < kChannels; ++c) any_range = any_range || !s.m.edits.range_scale[std::size_t(c)].empty();
  s.m.edits = EditMaps{};
  if (any_range) {
    std::vector<int> all(std::size_t(s.m.points()));
    for (int i = 0; i < s.m.points(); ++i) all[std::size_t(i)] = i;
    for (int c = 0; c < kChannels; ++c) s.resum(c, all);
  } else {
    for (int c = 0; c < kChannels; ++c)
      for (int i = 0; i < s.m.points(); ++i) s.refresh(c, i);
  }
  r.seconds = since(t0);
  return r;
}

EditReport Editor::transfer(const Model& donor, const Selection& sel) {
  return timed([&] { return edit::transfer(*impl_, donor, sel); });
}
EditReport Editor::filter(const FilterEdit& e, const Selection& sel) {
  return timed([&] { return edit::filter(*impl_, e, sel); });
}
EditReport Editor::block(const StrokeEdit& e, const Selection& sel) {
  return timed([&] { return edit::block(*impl_, e, sel); });
}
EditReport Editor::mix(const Model& other, const MixEdit& e, const Selection& sel) {
  return timed([&] { return edit::mix(*impl_, other, e, sel); });
}
EditReport Editor::import_textures(const TextureSet& tex) {
  return timed([&] { return edit::import_textures(*impl_, tex); });
}
TextureSet Editor::export_textures() const {
  return edit::export_textures(*impl_);
}

AppearanceMaps appearance_maps(const Model& model) {
  EditorOptions o;
  o.cache_bytes = 0;  // one pass: the cache would not be reused
  return Editor(model, o).maps();
}

std::array<MapStats, kChannels> map_stats(const std::array<std::vector<double>, kChannels>& map) {
  std::array<MapStats, kChannels> out{};
  for (int c = 0; c < kChannels; ++c) {
    const auto& v = map[std::size_t(c)];
    if (v.empty()) continue;
    MapStats s{std::numeric_limits<double>::infinity(), 0, -std::numeric_limits<double>::infinity()};
    for (double x : v) {
      s.min = std::min(s.min, x);
      s.max = std::max(s.max, x);
      s.mean += x;
    }
    s.mean /= double(v.size());
    out[std::size_t(c)] = s;
  }
  return out;
}

}  // namespace lucent
