// Data for pictures of a model (lucent view): the profile table P^_x(d) of every point and the
// planar sample relit by an irradiance pattern through R^_d = sqrt(P^_xi(d) P^_xo(-d)) (eq. 3).
#include <cmath>
#include <string>

#include "edit/parallel.hpp"
#include "lucent/edit.hpp"
#include "lucent/error.hpp"

namespace lucent {

std::vector<float> profile_table(const Model& m, int c) {
  const int N = m.points(), W = m.width(), H = m.height();
  const Window win = m.window();
  const int K = win.size();
  std::vector<float> P(std::size_t(N) * K, 0.0f);
  edit::parallel_for(N, 0, [&](int b, int e) {
    for (int i = b; i < e; ++i) {
      const int x = i % W, y = i / W;
      for (int k = 0; k < K; ++k) {
        const int xo = x + win.dx(k), yo = y + win.dy(k);
        if (xo < 0 || yo < 0 || xo >= W || yo >= H) continue;
        P[std::size_t(i) * K + k] = static_cast<float>(m.profile(c, i, win.dx(k), win.dy(k)));
      }
    }
  });
  return P;
}

std::array<std::vector<float>, kChannels> relight(const Model& m, const std::vector<float>& E) {
  const int N = m.points(), W = m.width();
  if (E.size() != std::size_t(N))
    throw InputError("", "irradiance", "needs one value per point (" + std::to_string(N) + ")");
  const Window win = m.window();
  const int K = win.size();
  const double p2 = m.pitch_mm() * m.pitch_mm();
  std::array<std::vector<float>, kChannels> out;
  for (int c = 0; c < kChannels; ++c) {
    const std::vector<float> P = profile_table(m, c);
    std::vector<float>& L = out[std::size_t(c)];
    L.assign(std::size_t(N), 0.0f);
    // Gather per exit point o: sum over entries i = o - d_k of R^(i, o) E(i); R^(i, o) pairs P_i at
    // offset d with P_o at -d (the mirror entry), so each output is written by one thread.
    edit::parallel_for(N, 0, [&](int b, int e) {
      for (int o = b; o < e; ++o) {
        const int xo = o % W, yo = o / W;
        double s = 0;
        for (int k = 0; k < K; ++k) {
          const int xi = xo - win.dx(k), yi = yo - win.dy(k);
          if (xi < 0 || yi < 0 || xi >= W || yi >= m.height()) continue;
          const int i = yi * W + xi;
          const double ei = E[std::size_t(i)];
          if (ei == 0) continue;
          s += std::sqrt(double(P[std::size_t(i) * K + k]) * P[std::size_t(o) * K + win.mirror(k)]) * ei;
        }
        L[std::size_t(o)] = static_cast<float>(p2 * s);
      }
    });
  }
  return out;
}

}  // namespace lucent
