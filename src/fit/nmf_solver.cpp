// Host routine of the windowed NMF (paper §III-C): buffers, kernel launches, the normalisation
// of every iteration, and the deterministic initialisation. Device code: kernels/nmf.cl.
#include "fit/nmf_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fit/profile.hpp"
#include "lucent/error.hpp"

namespace lucent::fit {

namespace {
// Work-groups of 16 x 1 points: neighbours along a row share almost all of their window's F
// and H rows in cache.
constexpr std::size_t kLocalX = 16, kLocalY = 1;

std::string build_options(const NmfLayout& lay, int S) {
  return "-DTV=" + std::to_string(lay.TV) + " -DNV=" + std::to_string(lay.TP / lay.TV) +
         " -DPY=" + std::to_string(lay.PY) + " -DS=" + std::to_string(S);
}

}  // namespace

NmfSolver::NmfSolver(const Context& ctx, const NmfLayout& layout, int knots)
    : rt_(*ctx.runtime()), lay_(layout), S_(knots) {
  if (lay_.T < 1) throw Error("NmfSolver: T must be >= 1");
  if (S_ < 2) throw Error("NmfSolver: need at least 2 knots");
  const std::string opts = build_options(lay_, S_);
  k_obj_ = rt_.kernel("nmf.cl", "nmf_objective", opts);
  k_h_ = rt_.kernel("nmf.cl", "nmf_update", opts);
  k_f_ = rt_.kernel("nmf.cl", "nmf_update", opts);
  off_ = rt_.upload(lay_.grid_offsets(), CL_MEM_READ_ONLY);
  global_ = cl::Range(std::size_t(lay_.W), std::size_t((lay_.H + lay_.PY - 1) / lay_.PY));
  global_obj_ = cl::Range(std::size_t(lay_.W), std::size_t(lay_.H));
  local_ = cl::Range(kLocalX, kLocalY);
  groups_ = cl::round_up(global_obj_.x, kLocalX) / kLocalX * (cl::round_up(global_obj_.y, kLocalY) / kLocalY);
  partial_ = rt_.alloc(groups_ * sizeof(float));
  F_ = rt_.alloc(lay_.factor_floats() * sizeof(float));
  H_ = rt_.alloc(lay_.factor_floats() * sizeof(float));
  rt_.fill_zero(F_);
  rt_.fill_zero(H_);
}

void NmfSolver::set_profiles(const std::vector<float>& P) {
  if (P.size() != lay_.entry_floats()) throw Error("NmfSolver::set_profiles: P does not match the layout");
  P_ = cl::Buffer();  // free the old one before allocating the new one
  P_ = rt_.upload(P, CL_MEM_READ_ONLY);
}

void NmfSolver::set_isotropic(const std::vector<float>& iso, const RadialKnots& knots) {
  if (knots.size() != S_ || iso.size() != std::size_t(lay_.points()) * S_)
    throw Error("NmfSolver::set_isotropic: knots do not match the layout");
  // Hat weights per offset, after `guard` zero entries (chunks of the blocked points start early).
  std::vector<cl_float> hat((std::size_t(lay_.guard) + lay_.K8 + lay_.guard) * 4, 0.0f);
  const Window win = lay_.window();
  for (int k = 0; k < lay_.K(); ++k) {
    const RadialKnots::Hat h = knots.hat(std::hypot(double(win.dx(k)), double(win.dy(k))));
    float* e = hat.data() + (std::size_t(lay_.guard) + k) * 4;
    e[0] = h.w0;
    e[1] = h.w1;
    e[2] = static_cast<float>(h.s);
  }
  hat_ = rt_.upload(hat, CL_MEM_READ_ONLY);
  iso_ = rt_.upload(iso, CL_MEM_READ_ONLY);
  // The F update forms G from the point's own knots; the H update reads G of the neighbours from
  // this exit-major array (a gather of their knots would be much slower).
  Gt_ = cl::Buffer();
  Gt_ = rt_.upload(isotropic_entries(lay_, iso, knots, true), CL_MEM_READ_ONLY);
}

void NmfSolver::set_loss(NmfLoss loss, double c_sparse) {
  loss_ = loss;
  c_sparse_ = static_cast<float>(c_sparse);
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

void NmfSolver::set_common(cl::Kernel& k, bool exit_major) const {
  k.arg(0, P_).arg(1, Gt_).arg(2, iso_).arg(3, hat_).arg(4, off_);
  const int args[7] = {lay_.W, lay_.H, lay_.R, lay_.Wp, lay_.top, lay_.K8, lay_.guard};
  for (unsigned a = 0; a < 7; ++a) k.arg(5 + a, args[a]);
  k.arg(12, c_sparse_).arg(13, cl_int(loss_ == NmfLoss::GKL ? 1 : 0)).arg(14, cl_int(exit_major ? 0 : 1));
}

double NmfSolver::sum_partials(std::size_t groups) {
  // Second pass of the reduction: a few hundred group sums, added in double on the host.
  std::vector<float> p(groups);
  rt_.read(partial_, p);
  double s = 0;
  for (float v : p) s += v;
  return s;
}

double NmfSolver::run_objective(bool write_fh) {
  if (write_fh && fh_.bytes() == 0) fh_ = rt_.alloc(lay_.entry_floats() * sizeof(float));
  if (write_fh) rt_.fill_zero(fh_);
  cl::Kernel& k = k_obj_;
  set_common(k, false);
  k.arg(15, F_).arg(16, H_).arg(17, write_fh ? fh_ : partial_).arg(18, int(write_fh ? 1 : 0)).arg(19, partial_);
  k.local(20, kLocalX * kLocalY * sizeof(float));
  rt_.launch(k, global_obj_, local_);
  return sum_partials(groups_);
}

double NmfSolver::objective() {
  return run_objective(false);
}

double NmfSolver::reconstruct(std::vector<float>& fh) {
  const double d = run_objective(true);
  fh.resize(lay_.entry_floats());
  rt_.read(fh_, fh);
  return d;
}

double NmfSolver::iterate(bool with_objective, NmfTiming* timing) {
  // H update: own rows H, neighbour rows F, G from the exit-major Gt; no objective.
  set_common(k_h_, true);
  k_h_.arg(15, H_).arg(16, F_).arg(17, cl_int(0)).arg(18, omega_).arg(19, partial_);
  k_h_.local(20, kLocalX * kLocalY * sizeof(float));
  const double th = rt_.launch(k_h_, global_, local_);
  set_common(k_f_, false);
  k_f_.arg(15, F_).arg(16, H_).arg(17, cl_int(with_objective ? 1 : 0)).arg(18, omega_).arg(19, partial_);
  k_f_.local(20, kLocalX * kLocalY * sizeof(float));
  const double tf = rt_.launch(k_f_, global_, local_);
  if (timing) *timing = {th, tf};
  const std::size_t groups = cl::round_up(global_.x, kLocalX) / kLocalX * (cl::round_up(global_.y, kLocalY) / kLocalY);
  return with_objective ? sum_partials(groups) : std::numeric_limits<double>::quiet_NaN();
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
constexpr double kInitSpread = 0.2;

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
        // FH starts within ~10% of 1, the isotropic term alone: the fit can only improve on it.
        F[lay.factor(t, x, y)] = static_cast<float>(1.0 + kInitSpread * (uniform(seed, 2 * channel, t, p) - 0.5));
        H[lay.factor(t, x, y)] =
            static_cast<float>((1.0 + kInitSpread * (uniform(seed, 2 * channel + 1, t, p) - 0.5)) / lay.T);
      }
}

}  // namespace lucent::fit
