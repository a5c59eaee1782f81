// Host side of the reconstruction-aware refinement (kernels/nmf_refine.cl): targets and point
// weights from the sample, the device buffers (double-buffered: the kernel reads neighbours of
// what it writes) and the block updates F, H, knots.
#include "fit/refine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "fit/parallel.hpp"
#include "fit/profile.hpp"
#include "lucent/error.hpp"

namespace lucent::fit {

std::vector<float> refine_point_weights(const Sample& sample) {
  std::vector<float> w(std::size_t(sample.points()), 0.0f);
  for (int i = 0; i < sample.points(); ++i) {
    double e = 0;
    for (int c = 0; c < kChannels; ++c)
      for (int k = 0; k < sample.window_size(); ++k)
        if (sample.valid(i, k)) e += std::max(0.0f, sample.at(c, i, k));
    w[std::size_t(i)] = e > 0 ? static_cast<float>(1.0 / e) : 0.0f;
  }
  return w;
}

std::vector<float> refine_targets(const Sample& sample, int c, const NmfLayout& lay, const std::vector<float>& w) {
  std::vector<float> beta(lay.entry_floats());
  refine_target_rows(sample, c, lay, w, 0, lay.H, beta.data());
  return beta;
}

namespace {
void refine_target_rows_serial(const Sample& sample, int c, const NmfLayout& lay, const std::vector<float>& w, int y0,
                               int y1, float* beta) {
  const std::size_t base = lay.row_begin(y0);
  std::fill(beta, beta + (lay.row_begin(y1) - base), kNoEntry);
  const Window win = sample.window();
  const float* rd = sample.channel(c);
  const std::size_t K = std::size_t(win.size());
  for_each_valid_entry_rows(lay, y0, y1, [&](int x, int y, int k, std::size_t e) {
    const std::size_t i = std::size_t(sample.point(x, y));
    const std::size_t o = std::size_t(sample.point(x + win.dx(k), y + win.dy(k)));
    // The same two float products in both directions: beta is exactly symmetric.
    const float a = w[i] * std::max(0.0f, rd[i * K + k]), b = w[o] * std::max(0.0f, rd[o * K + win.mirror(k)]);
    beta[e - base] = 0.5f * (a + b);
  });
}
}  // namespace

void refine_target_rows(const Sample& sample, int c, const NmfLayout& lay, const std::vector<float>& w, int y0, int y1,
                        float* beta) {
  // Rows are independent: all host threads.
  parallel_rows(y0, y1, [&](int a, int b) {
    refine_target_rows_serial(sample, c, lay, w, a, b, beta + (lay.row_begin(a) - lay.row_begin(y0)));
  });
}

namespace {
std::string options(const NmfLayout& lay, int S) {
  char f[32];
  std::snprintf(f, sizeof f, "%.9gf", kNmfFloor);
  return "-DVW=" + std::to_string(lay.VW) + " -DTERMS=" + std::to_string(lay.T) + " -DFLOOR=" + f +
         " -DGPLANE=" + std::to_string(lay.grid_plane()) + " -DS=" + std::to_string(S) +
         " -DKNOT_FLOOR=" + std::to_string(kKnotFloor) + "f";
}
}  // namespace

std::string ReconRefiner::program_options(const NmfLayout& layout, int S) { return options(layout, S); }

ReconRefiner::ReconRefiner(const Context& ctx, const NmfLayout& layout, const RadialKnots& knots,
                           const NmfTuning* tuning)
    : rt_(*ctx.runtime()), lay_(layout), knots_def_(knots), tune_(tuning ? *tuning : nmf_tuning(ctx)) {
  k_ = rt_.kernel("nmf_refine.cl", "nmf_refine", options(lay_, knots.size()));
  global_ = cl::Range(std::size_t((lay_.W + lay_.VW - 1) / lay_.VW), std::size_t(lay_.H));
  local_ = cl::Range(std::size_t(tune_.local_x), std::size_t(tune_.local_y));
  groups_ = cl::round_up(global_.x, local_.x) / local_.x * (cl::round_up(global_.y, local_.y) / local_.y);
  partial_ = rt_.alloc(groups_ * sizeof(float));
  hat_ = rt_.upload(nmf_hat_table(lay_, knots), CL_MEM_READ_ONLY);
  // F, H and the state buffers are allocated by set_state() and freed by release_data(): a fit
  // holds either the NMF's buffers or the refinement's, never both (docs/fitting.md, memory).
}

void ReconRefiner::release_data() {
  for (cl::Buffer* b : {&B_, &w_, &knots_, &knots_out_, &F_, &H_, &out_, &F_before_, &H_before_, &knots_before_})
    *b = cl::Buffer();
}

void ReconRefiner::allocate_data() {
  B_ = cl::Buffer();
  B_ = rt_.alloc(lay_.entry_floats() * sizeof(float), CL_MEM_READ_ONLY);
  w_ = rt_.upload(std::vector<float>(lay_.grid_plane(), 0.0f), CL_MEM_READ_ONLY);
}

void ReconRefiner::set_data(const std::vector<float>& beta, const std::vector<float>& weights) {
  if (beta.size() != lay_.entry_floats() || weights.size() != std::size_t(lay_.points()))
    throw Error("ReconRefiner::set_data: targets or weights do not match the layout");
  B_ = cl::Buffer();
  B_ = rt_.upload(beta, CL_MEM_READ_ONLY);
  w_ = rt_.upload(nmf_point_grid(lay_, weights), CL_MEM_READ_ONLY);
}

void ReconRefiner::set_data(const Sample& sample, int c, const std::vector<float>& weights) {
  if (weights.size() != std::size_t(lay_.points())) throw Error("ReconRefiner::set_data: weights do not match");
  B_ = cl::Buffer();
  B_ = rt_.alloc(lay_.entry_floats() * sizeof(float), CL_MEM_READ_ONLY);
  const int rows = stream_rows(lay_);
  std::vector<float> block;
  for (int y0 = 0; y0 < lay_.H; y0 += rows) {
    const int y1 = std::min(lay_.H, y0 + rows);
    block.resize(lay_.row_begin(y1) - lay_.row_begin(y0));
    refine_target_rows(sample, c, lay_, weights, y0, y1, block.data());
    rt_.write(B_, block.data(), block.size() * sizeof(float), lay_.row_begin(y0) * sizeof(float));
  }
  w_ = rt_.upload(nmf_point_grid(lay_, weights), CL_MEM_READ_ONLY);
}

void ReconRefiner::set_state(const RefineState& s) {
  const int S = knots_def_.size();
  if (s.iso.size() != std::size_t(lay_.points()) * S || s.F.size() != lay_.factor_floats() ||
      s.H.size() != lay_.factor_floats())
    throw Error("ReconRefiner::set_state: arrays do not match the layout");
  const std::vector<float> grid = nmf_knot_grid(lay_, s.iso, S);
  knots_ = rt_.upload(grid);
  knots_out_ = rt_.upload(grid);  // same zero border and zero last plane
  if (F_.bytes() == 0) {
    // The kernel writes only the points of the sample: out_'s zero border stays zero through
    // every swap, and F_, H_ get theirs from s.
    for (cl::Buffer* b : {&F_, &H_, &out_}) *b = rt_.alloc(lay_.factor_floats() * sizeof(float));
    rt_.fill_zero(out_);
  }
  rt_.write(F_, s.F.data(), s.F.size() * sizeof(float));
  rt_.write(H_, s.H.data(), s.H.size() * sizeof(float));
}

RefineState ReconRefiner::take_state() {
  for (cl::Buffer* b : {&B_, &w_, &knots_out_, &out_, &F_before_, &H_before_, &knots_before_}) *b = cl::Buffer();
  RefineState s = state();
  release_data();
  return s;
}

void ReconRefiner::save_before() {
  if (F_before_.bytes() == 0) {
    F_before_ = rt_.alloc(F_.bytes());
    H_before_ = rt_.alloc(H_.bytes());
    knots_before_ = rt_.alloc(knots_.bytes());
  }
  rt_.copy(F_, F_before_);
  rt_.copy(H_, H_before_);
  rt_.copy(knots_, knots_before_);
}

void ReconRefiner::restore_before() {
  rt_.copy(F_before_, F_);
  rt_.copy(H_before_, H_);
  rt_.copy(knots_before_, knots_);
}

RefineState ReconRefiner::state() {
  const int S = knots_def_.size();
  RefineState s;
  s.F.resize(lay_.factor_floats());
  s.H.resize(lay_.factor_floats());
  rt_.read(F_, s.F);
  rt_.read(H_, s.H);
  std::vector<float> grid(lay_.knot_floats(S));
  rt_.read(knots_, grid);
  s.iso.resize(std::size_t(lay_.points()) * S);
  for (int y = 0; y < lay_.H; ++y)
    for (int x = 0; x < lay_.W; ++x)
      for (int k = 0; k < S; ++k)
        s.iso[(std::size_t(y) * lay_.W + x) * S + k] = grid[std::size_t(k) * lay_.grid_plane() + lay_.grid(x, y)];
  return s;
}

void ReconRefiner::launch(int mode, bool update_h, double omega) {
  if (B_.bytes() == 0 || knots_.bytes() == 0) throw Error("ReconRefiner: set the data and the state first");
  cl::Kernel& k = k_;
  k.arg(0, B_).arg(1, w_).arg(2, knots_).arg(3, hat_).arg(4, update_h ? H_ : F_).arg(5, update_h ? F_ : H_);
  k.arg(6, out_).arg(7, knots_out_);
  const int geo[8] = {lay_.W, lay_.H, lay_.R, lay_.Wv, lay_.EB, lay_.Wp, lay_.left, lay_.top};
  for (unsigned a = 0; a < 8; ++a) k.arg(8 + a, geo[a]);
  k.arg(16, cl_int(update_h ? 1 : 0)).arg(17, cl_int(mode)).arg(18, cl_float(omega)).arg(19, partial_);
  k.local(20, local_.x * local_.y * sizeof(float));
  rt_.launch(k, global_, local_);
}

double ReconRefiner::sum_partials() {
  std::vector<float> p(groups_);
  rt_.read(partial_, p);
  double s = 0;
  for (float v : p) s += v;
  return s;
}

double ReconRefiner::objective() {
  launch(0, false);
  return sum_partials();
}

double ReconRefiner::iterate(bool knots, double omega) {
  launch(1, false, omega);
  std::swap(F_, out_);
  launch(1, true, omega);
  std::swap(H_, out_);
  if (knots) {
    launch(2, false, omega);
    std::swap(knots_, knots_out_);
  }
  return objective();
}

void ReconRefiner::finish_iteration(double omega) {
  std::swap(F_, out_);
  launch(1, true, omega);
  std::swap(H_, out_);
  launch(2, false, omega);
  std::swap(knots_, knots_out_);
}

std::vector<double> ReconRefiner::run(int iterations, double omega) {
  // J of a state comes with the F update that starts the next iteration (mode 3), so each step is
  // checked one launch late: if an over-relaxed step raised J, the state before it is restored
  // and the step redone with omega = 1 (the MM step, which cannot raise J). Three launches per
  // iteration; before each over-relaxed step the state is copied on the device (mode 3 writes
  // only out_, so F_, H_ and the knots still hold the state that was just checked).
  std::vector<double> J;
  bool unchecked = false;  // the last step was over-relaxed and its J not yet seen
  double prev = 0;         // J of the state saved by save_before()
  for (int steps = 0; steps < iterations;) {
    launch(3, false, omega);
    const double j = sum_partials();  // J of the state held: after `steps` steps
    if (unchecked && j > prev) {
      restore_before();
      ++rejected_;
      omega = omega < 1.1 ? 1.0 : 1.0 + 0.5 * (omega - 1.0);
      launch(1, false, 1.0);
      finish_iteration(1.0);  // the step redone, monotone
      unchecked = false;
      continue;
    }
    if (steps > 0) J.push_back(j);
    prev = j;
    if (omega > 1.0) save_before();
    finish_iteration(omega);
    unchecked = omega > 1.0;
    ++steps;
  }
  if (iterations > 0) {
    double j = objective();
    if (unchecked && j > prev) {
      restore_before();
      ++rejected_;
      j = iterate(true, 1.0);
    }
    J.push_back(j);
  }
  return J;
}

}  // namespace lucent::fit
