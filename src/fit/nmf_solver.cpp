// Host routine of the windowed NMF (paper §III-C): buffers, kernel launches, the normalisation
// of every iteration, and the deterministic initialisation. Device code: kernels/nmf.cl.
#include "fit/nmf_solver.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "lucent/error.hpp"

namespace lucent::fit {

namespace {
// Work-group of 1 x 8 blocks: the rows of a group share most of their H window in cache.
constexpr std::size_t kLocalX = 1, kLocalY = 8;

std::string build_options(const NmfLayout& lay) {
  return "-DT=" + std::to_string(lay.T) + " -DVW=" + std::to_string(lay.VW);
}
}  // namespace

NmfSolver::NmfSolver(const Context& ctx, const NmfLayout& layout) : rt_(*ctx.runtime()), lay_(layout) {
  if (lay_.T < 1) throw Error("NmfSolver: T must be >= 1");
  const std::string opts = build_options(lay_);
  k_obj_ = rt_.kernel("nmf.cl", "nmf_objective", opts);
  k_h_ = rt_.kernel("nmf.cl", "nmf_update_h", opts);
  k_f_ = rt_.kernel("nmf.cl", "nmf_update_f", opts);
  global_ = cl::Range(std::size_t(lay_.blocks_x()), std::size_t(lay_.H));
  local_ = cl::Range(kLocalX, kLocalY);
  groups_ = cl::round_up(global_.x, kLocalX) / kLocalX * (cl::round_up(global_.y, kLocalY) / kLocalY);
  partial_ = rt_.alloc(groups_ * sizeof(float));
  F_ = rt_.alloc(lay_.factor_floats() * sizeof(float));
  H_ = rt_.alloc(lay_.factor_floats() * sizeof(float));
  rt_.fill_zero(F_);
  rt_.fill_zero(H_);
}

void NmfSolver::set_target(const float* q) {
  q_ = cl::Buffer();  // free the old one before allocating the new one
  q_ = rt_.upload(q, lay_.entry_floats() * sizeof(float), CL_MEM_READ_ONLY);
}

void NmfSolver::set_weights(const float* w) {
  w_ = cl::Buffer();
  w_ = rt_.upload(w, lay_.entry_floats() * sizeof(float), CL_MEM_READ_ONLY);
}

void NmfSolver::set_factors(const std::vector<float>& F, const std::vector<float>& H) {
  if (F.size() != lay_.factor_floats() || H.size() != lay_.factor_floats())
    throw Error("NmfSolver::set_factors: factor arrays do not match the layout");
  rt_.write(F_, F.data(), F.size() * sizeof(float));
  rt_.write(H_, H.data(), H.size() * sizeof(float));
}

void NmfSolver::get_factors(std::vector<float>& F, std::vector<float>& H) {
  F.resize(lay_.factor_floats());
  H.resize(lay_.factor_floats());
  rt_.read(F_, F);
  rt_.read(H_, H);
}

void NmfSolver::set_geometry(cl::Kernel& k, unsigned first) const {
  const int args[8] = {lay_.W, lay_.H, lay_.R, lay_.Wv, lay_.Wp, static_cast<int>(lay_.fplane()),
                       static_cast<int>(lay_.eplane()), lay_.guard};
  for (unsigned a = 0; a < 8; ++a) k.arg(first + a, args[a]);
}

double NmfSolver::sum_partials() {
  // Second pass of the reduction: a few hundred group sums, added in double on the host.
  std::vector<float> p(groups_);
  rt_.read(partial_, p);
  double s = 0;
  for (float v : p) s += v;
  return s;
}

double NmfSolver::run_objective(bool write_fh) {
  if (write_fh && fh_.bytes() == 0) fh_ = rt_.alloc(lay_.entry_floats() * sizeof(float));
  if (write_fh) rt_.fill_zero(fh_);
  cl::Kernel& k = k_obj_;
  k.arg(0, q_).arg(1, w_).arg(2, F_).arg(3, H_);
  set_geometry(k, 4);
  k.arg(12, write_fh ? fh_ : partial_).arg(13, int(write_fh ? 1 : 0)).arg(14, partial_);
  k.local(15, kLocalX * kLocalY * sizeof(float));
  rt_.launch(k, global_, local_);
  return sum_partials();
}

double NmfSolver::objective() { return run_objective(false); }

double NmfSolver::reconstruct(std::vector<float>& fh) {
  const double d = run_objective(true);
  fh.resize(lay_.entry_floats());
  rt_.read(fh_, fh);
  return d;
}

double NmfSolver::iterate(NmfTiming* timing) {
  k_h_.arg(0, q_).arg(1, w_).arg(2, F_).arg(3, H_);
  set_geometry(k_h_, 4);
  const double th = rt_.launch(k_h_, global_, local_);
  k_f_.arg(0, q_).arg(1, w_).arg(2, F_).arg(3, H_);
  set_geometry(k_f_, 4);
  k_f_.arg(12, partial_).local(13, kLocalX * kLocalY * sizeof(float));
  const double tf = rt_.launch(k_f_, global_, local_);
  if (timing) *timing = {th, tf};
  return sum_partials();
}

void NmfSolver::normalize() {
  std::vector<float> F, H;
  get_factors(F, H);
  const double n = double(lay_.W) * lay_.H;
  for (int t = 0; t < lay_.T; ++t) {
    double sum = 0;
    for (int y = 0; y < lay_.H; ++y)
      for (int x = 0; x < lay_.W; ++x) sum += F[lay_.factor(t, x, y)];
    // A term that died out (all F = 0) stays as it is: there is nothing to rescale.
    if (!(sum > 0) || !std::isfinite(sum)) continue;
    const float s = static_cast<float>(n / sum);
    for (int y = 0; y < lay_.H; ++y)
      for (int x = 0; x < lay_.W; ++x) {
        F[lay_.factor(t, x, y)] *= s;
        H[lay_.factor(t, x, y)] /= s;
      }
  }
  set_factors(F, H);
}

// ---- initialisation -----------------------------------------------------------------------

namespace {
std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
// Uniform in [0, 1) from a hash of the identifiers: independent of layout and evaluation order.
double uniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  const std::uint64_t h = splitmix64(splitmix64(splitmix64(seed ^ (a << 48)) ^ (b << 32)) ^ c);
  return double(h >> 11) * 0x1.0p-53;
}
}  // namespace

void initial_factors(const NmfLayout& lay, std::uint64_t seed, int channel, std::vector<float>& F,
                     std::vector<float>& H) {
  F.assign(lay.factor_floats(), 0.0f);
  H.assign(lay.factor_floats(), 0.0f);
  for (int t = 0; t < lay.T; ++t)
    for (int y = 0; y < lay.H; ++y)
      for (int x = 0; x < lay.W; ++x) {
        const std::uint64_t p = std::uint64_t(y) * lay.W + x;
        F[lay.factor(t, x, y)] = static_cast<float>(0.5 + uniform(seed, 2 * channel, t, p));
        H[lay.factor(t, x, y)] = static_cast<float>((0.5 + uniform(seed, 2 * channel + 1, t, p)) / lay.T);
      }
}

}  // namespace lucent::fit
