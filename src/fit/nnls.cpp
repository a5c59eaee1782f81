// Lawson-Hanson active-set NNLS on normal equations (Solving Least Squares Problems, 1974, ch. 23),
// with a tiny ridge so that rank-deficient passive sets (knots with little data) stay solvable.
#include "fit/nnls.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace lucent::fit {

namespace {
// Solves M_PP z = b_P for the passive set P (indices with passive[i]).
Eigen::VectorXd solve_passive(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const std::vector<int>& idx,
                              double ridge) {
  const int m = static_cast<int>(idx.size());
  Eigen::MatrixXd A(m, m);
  Eigen::VectorXd r(m);
  for (int a = 0; a < m; ++a) {
    r(a) = b(idx[a]);
    for (int c = 0; c < m; ++c) A(a, c) = M(idx[a], idx[c]);
    A(a, a) += ridge;
  }
  return A.ldlt().solve(r);
}
}  // namespace

Eigen::VectorXd nnls_normal(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const Eigen::VectorXd* start) {
  const int n = static_cast<int>(b.size());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const double scale = std::max(M.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  const double ridge = 1e-12 * scale;
  const double tol = 1e-12 * std::max(b.cwiseAbs().maxCoeff(), 1e-300);
  std::vector<char> passive(n, 0);
  if (start && start->size() == n) {
    // Warm start: the unconstrained solution on the previous support, if it is feasible.
    std::vector<int> idx;
    for (int i = 0; i < n; ++i)
      if ((*start)(i) > 0) idx.push_back(i);
    if (!idx.empty()) {
      const Eigen::VectorXd z = solve_passive(M, b, idx, ridge);
      if ((z.array() > 0).all())
        for (std::size_t a = 0; a < idx.size(); ++a) {
          x(idx[a]) = z(Eigen::Index(a));
          passive[idx[a]] = 1;
        }
    }
  }
  for (int outer = 0; outer < 3 * n + 3; ++outer) {
    const Eigen::VectorXd g = b - M * x;  // negative gradient
    int j = -1;
    double best = tol;
    for (int i = 0; i < n; ++i)
      if (!passive[i] && g(i) > best) {
        best = g(i);
        j = i;
      }
    if (j < 0) break;
    passive[j] = 1;
    for (int inner = 0; inner < 3 * n + 3; ++inner) {
      std::vector<int> idx;
      for (int i = 0; i < n; ++i)
        if (passive[i]) idx.push_back(i);
      const Eigen::VectorXd z = solve_passive(M, b, idx, ridge);
      bool feasible = true;
      for (int a = 0; a < z.size(); ++a) feasible = feasible && z(a) > 0;
      if (feasible) {
        for (int a = 0; a < z.size(); ++a) x(idx[a]) = z(a);
        break;
      }
      // Step from x towards z until the first passive variable hits 0, then drop it.
      double alpha = 1;
      int hit = -1;
      for (int a = 0; a < z.size(); ++a)
        if (z(a) <= 0) {
          const double t = x(idx[a]) / (x(idx[a]) - z(a));
          if (hit < 0 || t < alpha) {
            alpha = t;
            hit = a;
          }
        }
      for (int a = 0; a < z.size(); ++a) {
        x(idx[a]) += alpha * (z(a) - x(idx[a]));
        if (a == hit || x(idx[a]) <= 0) {
          x(idx[a]) = 0;
          passive[idx[a]] = 0;
        }
      }
    }
  }
  return x.cwiseMax(0.0);
}

}  // namespace lucent::fit
