// The model file: load-then-save is exact, and every reader check (corrupt file, wrong kind,
// missing layer, NaN, negative values, sizes) gives an InputError naming the file.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "fit_support.hpp"
#include "io/exr_file.hpp"
#include "lucent/error.hpp"
#include "lucent/fit.hpp"
#include "lucent/io.hpp"
#include "lucent/model_io.hpp"
#include "support.hpp"

using namespace lucent;

namespace {

// A small model with every field set, without a fit: deterministic values.
Model sample_model(ModelKind kind) {
  Model m(kind, 5, 4, 2, 0.25, RadialKnots::for_window(4, 2), kind == ModelKind::Ours ? 3 : 0);
  for (std::size_t n = 0; n < m.iso_values().size(); ++n) m.iso_values()[n] = 0.1f + 0.01f * float(n % 17);
  for (int c = 0; c < kChannels; ++c) {
    Factors& f = m.factors(c);
    for (std::size_t n = 0; n < f.F.size(); ++n) f.F[n] = 0.5f + 0.03f * float((n + c) % 11);
    for (std::size_t n = 0; n < f.H.size(); ++n) f.H[n] = 0.2f + 0.07f * float((n * 3 + c) % 7);
  }
  m.fit.loss = "gkl";
  m.fit.sparsity = 0.01;
  m.fit.seed = 1234567890123ull;
  m.fit.max_iterations = 77;
  m.fit.tolerance = 1e-4;
  m.fit.iterations = {10, 11, 12};
  m.fit.objective = {1.5, 2.5, 3.25};
  m.fit.seconds = 1.25;
  m.fit.errors.valid = true;
  m.fit.errors.l1 = {0.01, 0.02, 0.125};
  m.fit.errors.l2 = {0.015, 0.025, 0.25};
  m.fit.errors.l2_global = 0.03125;
  m.fit.errors.l1_channel = {ErrorStats{0.01, 0.02, 0.03}, ErrorStats{0.04, 0.05, 0.06}, ErrorStats{0.07, 0.08, 0.09}};
  m.fit.errors.l2_global_channel = {0.1, 0.2, 0.3};
  return m;
}

void check_equal(const Model& a, const Model& b) {
  CHECK(a.kind() == b.kind());
  CHECK(a.width() == b.width());
  CHECK(a.height() == b.height());
  CHECK(a.radius() == b.radius());
  CHECK(a.pitch_mm() == b.pitch_mm());
  CHECK(a.terms() == b.terms());
  CHECK(a.knots().radii() == b.knots().radii());
  CHECK(a.iso_values() == b.iso_values());
  for (int c = 0; c < kChannels; ++c) {
    CHECK(a.factors(c).F == b.factors(c).F);
    CHECK(a.factors(c).H == b.factors(c).H);
    CHECK(a.edits.albedo_scale[c] == b.edits.albedo_scale[c]);
    CHECK(a.edits.range_scale[c] == b.edits.range_scale[c]);
  }
  CHECK(a.fit.loss == b.fit.loss);
  CHECK(a.fit.seed == b.fit.seed);
  CHECK(a.fit.iterations == b.fit.iterations);
  CHECK(a.fit.errors.valid == b.fit.errors.valid);
  CHECK(a.fit.errors.l1.avg == b.fit.errors.l1.avg);
  CHECK(a.fit.errors.l2_global == b.fit.errors.l2_global);
  CHECK(a.fit.errors.l1_channel[2].max == b.fit.errors.l1_channel[2].max);
}

// Rewrites the model file at `path` with one plane changed.
void tamper(const std::string& path, const std::string& channel, int pixel, float value) {
  const exr::Reader r(path);
  std::vector<std::string> names;
  for (const auto& ch : r.header().channels) names.push_back(ch.name);
  exr::Image img = r.read_image(names);
  img.planes[channel][pixel] = value;
  exr::write_image(path, img);
}

}  // namespace

TEST_CASE("fit: model file round trip is exact", "[fit][io]") {
  test::TempDir dir;
  for (ModelKind kind : {ModelKind::Ours, ModelKind::SubEdit}) {
    Model m = sample_model(kind);
    if (kind == ModelKind::Ours) {
      m.edits.albedo_scale[1].assign(m.points(), 0.75f);
      m.edits.range_scale[1].assign(m.points(), 1.5f);
    }
    const std::string a = dir.file("a.exr"), b = dir.file("b.exr");
    write_model(a, m);
    const Model m1 = read_model(a);
    check_equal(m, m1);
    write_model(b, m1);
    check_equal(m1, read_model(b));
    if (kind == ModelKind::Ours) {
      // The layers are named as docs/formats.md says.
      const ExrHeader h = read_exr_header(a);
      std::vector<std::string> names;
      for (const auto& c : h.channels) names.push_back(c.name);
      CHECK(std::count(names.begin(), names.end(), "F.2.B") == 1);
      CHECK(std::count(names.begin(), names.end(), "H.0.R") == 1);
      CHECK(std::count(names.begin(), names.end(), "iso.3.G") == 1);
      CHECK(std::count(names.begin(), names.end(), "edit.range.G") == 1);
      CHECK(h.width == 5);
      CHECK(h.height == 4);
    }
  }
}

TEST_CASE("fit: model file readers refuse bad files with the file named", "[fit][io]") {
  test::TempDir dir;
  const std::string good = dir.file("m.exr");
  write_model(good, sample_model(ModelKind::Ours));
  auto refuses = [](const std::string& path, const std::string& needle) {
    try {
      (void)read_model(path);
      FAIL("accepted " << path);
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(e.file() == path);
      CHECK(std::string(e.what()).find(needle) != std::string::npos);
    }
  };
  SECTION("missing and corrupt files") {
    refuses(dir.file("missing.exr"), "");
    const std::string bad = dir.file("bad.exr");
    std::ofstream(bad) << "not an exr file";
    refuses(bad, "");
    // Truncated: the first half of a good file.
    const auto size = std::filesystem::file_size(good);
    std::ifstream in(good, std::ios::binary);
    std::string bytes(size / 2, '\0');
    in.read(bytes.data(), std::streamsize(bytes.size()));
    const std::string cut = dir.file("cut.exr");
    std::ofstream(cut, std::ios::binary) << bytes;
    refuses(cut, "");
  }
  SECTION("a sample atlas is not a model") {
    const std::string atlas = dir.file("atlas.exr");
    write_atlas(atlas, test::blocked_sample(4, 3, 1, 1));
    refuses(atlas, "sample");
  }
  SECTION("NaN and negative values") {
    tamper(good, "F.1.G", 3, std::numeric_limits<float>::quiet_NaN());
    refuses(good, "NaN");
    write_model(good, sample_model(ModelKind::Ours));
    tamper(good, "iso.0.R", 7, -0.5f);
    refuses(good, "negative");
  }
  SECTION("writing refuses invalid models and leaves no file") {
    Model m = sample_model(ModelKind::Ours);
    m.factors(0).H[4] = -1.0f;
    const std::string out = dir.file("out.exr");
    CHECK_THROWS_AS(write_model(out, m), InputError);
    CHECK(!std::filesystem::exists(out));
  }
}
