// Host routine of the windowed NMF (paper §III-C): buffers, kernel launches, the normalisation
// of every iteration, and the deterministic initialisation. Device code: kernels/nmf.cl.
#include "fit/nmf_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "fit/profile.hpp"
#include "lucent/error.hpp"

namespace lucent::fit {

namespace {

/// Half the vector registers of a CPU with this float width: AVX-512 (float16) has 32, narrower
/// widths (AVX2, SSE) 16. The register blocks of the row passes are sized to it.
int half_registers(int vector_width) {
  return vector_width >= 16 ? 16 : 8;
}

/// Point rows per work-item of the kernel (the row passes only).
int rows_per_item(const NmfTuning& tune) {
  return tune.row_pass ? std::clamp(tune.rows_per_item, 1, 4) : 1;
}

/// Terms of X per block of the FH pass: all T while the RB rows of X fit in half the registers.
int fh_block(const NmfLayout& lay, const NmfTuning& tune) {
  const int rb = rows_per_item(tune);
  const int ta = tune.fh_block > 0 ? tune.fh_block : std::max(1, half_registers(tune.vector_width) / rb);
  return std::clamp(std::min(ta, lay.T), 1, 32);
}

std::string build_options(const NmfLayout& lay, double floor, const NmfTuning& tune) {
  char f[32];
  std::snprintf(f, sizeof f, "%.9gf", floor);
  return "-DVW=" + std::to_string(lay.VW) + " -DTERMS=" + std::to_string(lay.T) + " -DFLOOR=" + f +
         " -DGPLANE=" + std::to_string(lay.grid_plane()) + " -DWIN_R=" + std::to_string(lay.R) +
         " -DROWPASS=" + (tune.row_pass ? "1" : "0") + " -DTB=" + std::to_string(std::clamp(tune.term_block, 1, 32)) +
         " -DRECIP_NEWTON=" + (tune.newton_recip ? "1" : "0") + " -DRB=" + std::to_string(rows_per_item(tune)) +
         " -DTA=" + std::to_string(fh_block(lay, tune));
}

int env_int(const char* name, int lo, int hi, int fallback) {
  const char* env = std::getenv(name);
  if (!env || !*env) return fallback;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (*end || v < lo || v > hi)
    throw InputError("", name,
                     "must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" + env + "'");
  return int(v);
}

bool valid_width(int v) {
  return v == 1 || v == 2 || v == 4 || v == 8 || v == 16;
}

}  // namespace

NmfTuning nmf_tuning(const Context& ctx) {
  const DeviceInfo& d = ctx.device();
  NmfTuning t;
  if (d.type == "gpu") {
    // One point per work-item; a warp's 32 points form one entry block (coalesced loads of P).
    t.vector_width = 1;
    t.entry_block = 32;
    t.local_x = 32;
    t.local_y = 4;
  } else {
    // Lanes = points: the native float vector width (docs/fitting.md measures 4 / 8 / 16).
    const unsigned w = std::max(d.native_vector_width_float, d.preferred_float_width);
    t.vector_width = valid_width(int(w)) ? int(w) : 8;
    // Row passes with 2 TB sums in registers: float16 means AVX-512 (32 vector registers),
    // narrower widths AVX2 or SSE (16); docs/fitting.md measures the block sizes.
    // Two point rows per work-item share every load of the other factor's rows; the divide
    // beat the Newton reciprocal once the loads were shared (docs/fitting.md, round 3).
    t.row_pass = true;
    t.newton_recip = false;
    t.rows_per_item = 2;
  }
  if (const char* env = std::getenv("LUCENT_NMF_VW"); env && *env) {
    const int v = std::atoi(env);
    if (!valid_width(v))
      throw InputError("", "LUCENT_NMF_VW", std::string("must be 1, 2, 4, 8 or 16, got '") + env + "'");
    t.vector_width = v;
    if (t.entry_block > 0 && t.entry_block % v) t.entry_block = 32;
  }
  t.row_pass = env_int("LUCENT_NMF_ROWPASS", 0, 1, t.row_pass ? 1 : 0) == 1;
  t.newton_recip = env_int("LUCENT_NMF_NEWTON", 0, 1, t.newton_recip ? 1 : 0) == 1;
  t.rows_per_item = env_int("LUCENT_NMF_RB", 1, 4, t.rows_per_item);
  if (t.row_pass) {
    // Pass B keeps 2 RB TB sums in registers, beside 2 RB coefficients: half the registers.
    t.term_block = std::max(1, half_registers(t.vector_width) / (2 * std::clamp(t.rows_per_item, 1, 4)));
  }
  t.term_block = env_int("LUCENT_NMF_TB", 1, 32, t.term_block);
  t.fh_block = env_int("LUCENT_NMF_TA", 0, 32, t.fh_block);
  return t;
}

std::string NmfSolver::program_options(const NmfLayout& layout, double floor, const NmfTuning& tuning) {
  return build_options(layout, floor, tuning);
}

NmfSolver::NmfSolver(const Context& ctx, const NmfLayout& layout, int knots, double floor, const NmfTuning* tuning)
    : rt_(*ctx.runtime()), lay_(layout), tune_(tuning ? *tuning : nmf_tuning(ctx)), S_(knots) {
  if (lay_.T < 1) throw Error("NmfSolver: T must be >= 1");
  if (S_ < 2) throw Error("NmfSolver: need at least 2 knots");
  if (!valid_width(lay_.VW)) throw Error("NmfSolver: vector width must be 1, 2, 4, 8 or 16");
  k_ = rt_.kernel("nmf.cl", "nmf_update", build_options(lay_, floor, tune_));
  const int rb = rows_per_item(tune_);
  global_ = cl::Range(std::size_t((lay_.W + lay_.VW - 1) / lay_.VW), std::size_t((lay_.H + rb - 1) / rb));
  local_ = cl::Range(std::size_t(tune_.local_x), std::size_t(tune_.local_y));
  groups_ = cl::round_up(global_.x, local_.x) / local_.x * (cl::round_up(global_.y, local_.y) / local_.y);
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

std::vector<float> nmf_hat_table(const NmfLayout& lay, const RadialKnots& knots) {
  std::vector<float> hat(std::size_t(lay.K()) * 4, 0.0f);
  const Window win = lay.window();
  for (int k = 0; k < lay.K(); ++k) {
    const RadialKnots::Hat h = knots.hat(std::hypot(double(win.dx(k)), double(win.dy(k))));
    hat[std::size_t(k) * 4] = h.w0;
    hat[std::size_t(k) * 4 + 1] = h.w1;
    hat[std::size_t(k) * 4 + 2] = static_cast<float>(h.s);
    // The offset of knot plane s on the grid, as the bits of an int (no conversion in the loop).
    const std::int32_t plane = std::int32_t(h.s) * std::int32_t(lay.grid_plane());
    std::memcpy(&hat[std::size_t(k) * 4 + 3], &plane, sizeof plane);
  }
  return hat;
}

std::vector<float> nmf_knot_grid(const NmfLayout& lay, const std::vector<float>& iso, int S) {
  std::vector<float> grid(lay.knot_floats(S), 0.0f);
  for (int s = 0; s < S; ++s)
    for (int y = 0; y < lay.H; ++y)
      for (int x = 0; x < lay.W; ++x)
        grid[std::size_t(s) * lay.grid_plane() + lay.grid(x, y)] = iso[(std::size_t(y) * lay.W + x) * S + s];
  return grid;
}

std::vector<float> nmf_point_grid(const NmfLayout& lay, const std::vector<float>& v) {
  std::vector<float> grid(lay.grid_plane(), 0.0f);
  for (int y = 0; y < lay.H; ++y)
    for (int x = 0; x < lay.W; ++x) grid[lay.grid(x, y)] = v[std::size_t(y) * lay.W + x];
  return grid;
}

void NmfSolver::allocate_profiles() {
  P_ = cl::Buffer();
  P_ = rt_.alloc(lay_.entry_floats() * sizeof(float), CL_MEM_READ_ONLY);
}

void NmfSolver::write_profile_rows(int y0, int y1, const std::vector<float>& rows) {
  const std::size_t begin = lay_.row_begin(y0), n = lay_.row_begin(y1) - begin;
  if (P_.bytes() != lay_.entry_floats() * sizeof(float) || rows.size() != n || y0 < 0 || y1 > lay_.H)
    throw Error("NmfSolver::write_profile_rows: rows do not match the layout");
  rt_.write(P_, rows.data(), n * sizeof(float), begin * sizeof(float));
}

void NmfSolver::set_isotropic(const std::vector<float>& iso, const RadialKnots& knots) {
  if (knots.size() != S_ || iso.size() != std::size_t(lay_.points()) * S_)
    throw Error("NmfSolver::set_isotropic: knots do not match the layout");
  hat_ = rt_.upload(nmf_hat_table(lay_, knots), CL_MEM_READ_ONLY);
  // Knot planes on the zero-bordered grid (the H update reads the knots of neighbours).
  knots_ = rt_.upload(nmf_knot_grid(lay_, iso, S_), CL_MEM_READ_ONLY);
}

void NmfSolver::set_loss(NmfLoss loss, double c_sparse) {
  loss_ = loss;
  c_sparse_ = static_cast<float>(c_sparse);
}

void NmfSolver::release_buffers() {
  for (cl::Buffer* b : {&P_, &knots_, &hat_, &F_, &H_, &fh_}) *b = cl::Buffer();
}

void NmfSolver::set_factors(const std::vector<float>& F, const std::vector<float>& H) {
  if (F.size() != lay_.factor_floats() || H.size() != lay_.factor_floats())
    throw Error("NmfSolver::set_factors: factor arrays do not match the layout");
  if (F_.bytes() == 0) {  // after release_buffers(); F and H carry their zero borders
    F_ = rt_.alloc(lay_.factor_floats() * sizeof(float));
    H_ = rt_.alloc(lay_.factor_floats() * sizeof(float));
  }
  rt_.write(F_, F.data(), F.size() * sizeof(float));
  rt_.write(H_, H.data(), H.size() * sizeof(float));
}

void NmfSolver::get_factors(std::vector<float>& F, std::vector<float>& H) {
  F.resize(lay_.factor_floats());
  H.resize(lay_.factor_floats());
  rt_.read(F_, F);
  rt_.read(H_, H);
}

void NmfSolver::set_factors(const Factors& f) {
  if (f.T != lay_.T || f.N != lay_.points()) throw Error("NmfSolver::set_factors: factors do not match the layout");
  std::vector<float> F(lay_.factor_floats(), 0.0f), H(lay_.factor_floats(), 0.0f);
  for (int t = 0; t < lay_.T; ++t)
    for (int y = 0; y < lay_.H; ++y)
      for (int x = 0; x < lay_.W; ++x) {
        F[lay_.factor(t, x, y)] = f.f(y * lay_.W + x, t);
        H[lay_.factor(t, x, y)] = f.h(t, y * lay_.W + x);
      }
  set_factors(F, H);
}

void NmfSolver::get_factors(Factors& f) {
  std::vector<float> F, H;
  get_factors(F, H);
  f = Factors(lay_.T, lay_.points());
  for (int t = 0; t < lay_.T; ++t)
    for (int y = 0; y < lay_.H; ++y)
      for (int x = 0; x < lay_.W; ++x) {
        f.f(y * lay_.W + x, t) = F[lay_.factor(t, x, y)];
        f.h(t, y * lay_.W + x) = H[lay_.factor(t, x, y)];
      }
}

double NmfSolver::sum_partials() {
  // Second pass of the reduction: a few hundred group sums, added in double on the host.
  std::vector<float> p(groups_);
  rt_.read(partial_, p);
  double s = 0;
  for (float v : p) s += v;
  return s;
}

double NmfSolver::launch(bool update_h, int mode, bool with_objective, bool write_fh, double* seconds) {
  if (P_.bytes() == 0 || knots_.bytes() == 0) throw Error("NmfSolver: set the profiles and the knots first");
  if (write_fh && fh_.bytes() == 0) fh_ = rt_.alloc(lay_.entry_floats() * sizeof(float));
  if (write_fh) rt_.fill_zero(fh_);
  cl::Kernel& k = k_;
  // H update: own rows H, neighbour rows F, G from the knots of the entry point j + d.
  const cl::Buffer& Y = update_h ? F_ : H_;
  k.arg(0, P_).arg(1, knots_).arg(2, hat_).arg(3, update_h ? H_ : F_).arg(4, Y).arg(5, Y);
  const int geo[8] = {lay_.W, lay_.H, lay_.R, lay_.Wv, lay_.EB, lay_.Wp, lay_.left, lay_.top};
  for (unsigned a = 0; a < 8; ++a) k.arg(6 + a, geo[a]);
  k.arg(14, c_sparse_).arg(15, cl_int(loss_ == NmfLoss::GKL ? 1 : 0)).arg(16, cl_int(update_h ? 1 : 0));
  k.arg(17, cl_int(mode)).arg(18, cl_int(with_objective ? 1 : 0)).arg(19, omega_);
  k.arg(20, write_fh ? fh_ : partial_).arg(21, cl_int(write_fh ? 1 : 0)).arg(22, partial_);
  k.local(23, local_.x * local_.y * sizeof(float));
  const double s = rt_.launch(k, global_, local_);
  if (seconds) *seconds = s;
  return with_objective ? sum_partials() : std::numeric_limits<double>::quiet_NaN();
}

double NmfSolver::objective() {
  return launch(false, 0, true, false);
}

double NmfSolver::reconstruct(std::vector<float>& fh) {
  const double d = launch(false, 0, true, true);
  fh.resize(lay_.entry_floats());
  rt_.read(fh_, fh);
  return d;
}

double NmfSolver::iterate(bool with_objective, NmfTiming* timing) {
  NmfTiming t;
  launch(true, 1, false, false, &t.update_h);
  const double d = launch(false, 1, with_objective, false, &t.update_f);
  if (timing) *timing = t;
  return d;
}

void NmfSolver::normalize() {
  std::vector<float> F, H;
  get_factors(F, H);
  normalize(lay_, F, H);
  set_factors(F, H);
}

void NmfSolver::normalize(const NmfLayout& lay, std::vector<float>& F, std::vector<float>& H) {
  const double n = double(lay.W) * lay.H;
  for (int t = 0; t < lay.T; ++t) {
    double sum = 0;
    for (int y = 0; y < lay.H; ++y)
      for (int x = 0; x < lay.W; ++x) sum += F[lay.factor(t, x, y)];
    // A term that died out (all F = 0) stays as it is: there is nothing to rescale.
    if (!(sum > 0) || !std::isfinite(sum)) continue;
    const float s = static_cast<float>(n / sum);
    for (int y = 0; y < lay.H; ++y)
      for (int x = 0; x < lay.W; ++x) {
        F[lay.factor(t, x, y)] *= s;
        H[lay.factor(t, x, y)] /= s;
      }
  }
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
