// `lucent view model.exr -o picture.png [--sheet | --maps | --profiles X,Y/X,Y | --before B.exr |
// --lit]`: the pictures people look at (docs/editing.md "Pictures"): the F/H contact sheet (paper
// Fig. 4), albedo and range maps with colour bars, 2-D profiles at chosen points (measured vs ours
// vs SubEdit, Fig. 3), before/after of an edit, the sample lit by stripes.
#include <fmt/core.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "io/output_guard.hpp"
#include "lucent/error.hpp"
#include "lucent/image.hpp"
#include "lucent/io.hpp"
#include "lucent/model_io.hpp"
#include "view_pictures.hpp"

namespace lucent::cli {

namespace {

struct ViewArgs {
  std::string model, output, sample, before, points, channel = "G";
  std::vector<std::string> compare;
  bool sheet = false, maps = false, lit = false;
  int terms = 16, period = 8;
};

std::vector<ViewPoint> parse_points(const std::string& text, const Model& m) {
  std::vector<ViewPoint> out;
  std::size_t b = 0;
  while (b <= text.size()) {
    const std::size_t e = std::min(text.find('/', b), text.size());
    const std::string p = text.substr(b, e - b);
    int x = 0, y = 0;
    char extra = 0;
    if (std::sscanf(p.c_str(), "%d,%d%c", &x, &y, &extra) != 2)
      throw InputError("", "--profiles", "'" + p + "' is not x,y (points are separated by /)");
    if (x < 0 || y < 0 || x >= m.width() || y >= m.height())
      throw InputError("", "--profiles",
                       fmt::format("point ({}, {}) lies outside the {}x{} model", x, y, m.width(), m.height()));
    out.push_back({x, y});
    b = e + 1;
  }
  return out;
}

void run_view(const ViewArgs& a) {
  const int modes = int(a.sheet) + int(a.maps) + int(a.lit) + int(!a.points.empty()) + int(!a.before.empty());
  if (modes > 1) throw InputError("", "", "choose one of --sheet, --maps, --profiles, --before, --lit");
  const int c = a.channel == "R" ? 0 : a.channel == "G" ? 1 : 2;
  OutputSet files;
  files.input(a.model, "model");
  if (!a.sample.empty()) files.input(a.sample, "--sample");
  if (!a.before.empty()) files.input(a.before, "--before");
  for (const auto& m : a.compare) files.input(m, "--compare");
  files.output(a.output, "-o");
  files.check();
  const Model m = read_model(a.model);
  const std::string name = std::filesystem::path(a.model).filename().string();
  Image pic;
  if (!a.points.empty()) {
    std::vector<Model> others;
    for (const auto& p : a.compare) {
      others.push_back(read_model(p));
      if (others.back().width() != m.width() || others.back().height() != m.height() ||
          others.back().radius() != m.radius())
        throw InputError(p, "--compare", "differs from " + a.model + " in size or window");
    }
    Sample s;
    if (!a.sample.empty()) {
      s = read_atlas(a.sample);
      if (s.width() != m.width() || s.height() != m.height() || s.radius() != m.radius())
        throw InputError(a.sample, "--sample", "differs from " + a.model + " in size or window");
    }
    std::vector<const Model*> models{&m};
    std::vector<std::string> names{fmt::format("{} ({})", to_string(m.kind()), name)};
    for (std::size_t n = 0; n < others.size(); ++n) {
      models.push_back(&others[n]);
      names.push_back(
          fmt::format("{} ({})", to_string(others[n].kind()), std::filesystem::path(a.compare[n]).filename().string()));
    }
    pic = profiles_sheet(models, names, a.sample.empty() ? nullptr : &s, parse_points(a.points, m), c);
  } else if (!a.before.empty()) {
    const Model b = read_model(a.before);
    if (b.width() != m.width() || b.height() != m.height())
      throw InputError(a.before, "--before", "differs from " + a.model + " in size");
    pic = before_after_sheet(b, m, c, a.period,
                             fmt::format("{} -> {}", std::filesystem::path(a.before).filename().string(), name));
  } else if (a.maps) {
    pic = maps_sheet(m, fmt::format("{}: albedo A_x and range mu_x (eq. 4)", name));
  } else if (a.lit) {
    std::vector<float> E(std::size_t(m.points()), 1.0f);
    double white = 0;
    for (const auto& ch : relight(m, E))
      for (float v : ch) white = std::max(white, double(v));
    pic = upscale(lit_image(m, a.period, white > 0 ? white : 1.0), view_scale(m.width(), m.height(), 384));
  } else {
    if (m.kind() != ModelKind::Ours || m.terms() == 0)
      throw InputError(a.model, "--sheet", "a SubEdit model has no F and H images (try --maps)");
    pic = fh_sheet(
        m, c, a.terms,
        fmt::format("{}: F (top) and H (bottom), channel {}, white = the image's 99th percentile", name, a.channel));
  }
  write_png(files.stage(a.output), pic, PngOptions{8, false, 1.0});
  files.commit();
  fmt::print("wrote {} ({}x{} pixels)\n", a.output, pic.width, pic.height);
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("view", "Pictures of a model: F/H sheet, maps, profiles, before/after (PNG)");
  auto a = std::make_shared<ViewArgs>();
  cmd->add_option("model", a->model, "Model file (.exr)")->required();
  cmd->add_option("-o,--output", a->output, "Picture to write (.png)")->required();
  cmd->add_flag("--sheet", a->sheet, "F.t and H.t images as a labelled contact sheet (default; paper Fig. 4)");
  cmd->add_flag("--maps", a->maps, "Albedo and range maps with colour bars (eq. 4)");
  cmd->add_option("--profiles", a->points, "2-D profiles P_x(d) at points x,y/x,y/... (paper Fig. 3)");
  cmd->add_option("--sample", a->sample, "--profiles: the measured sample atlas, shown first");
  cmd->add_option("--compare", a->compare, "--profiles: more models (e.g. SubEdit) shown beside");
  cmd->add_option("--before", a->before, "Before/after of an edit: the model before it");
  cmd->add_flag("--lit", a->lit, "The sample lit by vertical stripes");
  cmd->add_option("--period", a->period, "Stripe period in pixels (--lit, --before)")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--channel", a->channel, "Colour channel of single-channel pictures")
      ->capture_default_str()
      ->check(CLI::IsMember({"R", "G", "B"}));
  cmd->add_option("--terms", a->terms, "--sheet: at most this many terms")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  cmd->callback([a] { run_view(*a); });
}

}  // namespace lucent::cli
