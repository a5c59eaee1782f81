// Small non-negative least squares on normal equations (Lawson & Hanson's active-set method):
// the isotropic knot fit and the SubEdit block solves have 8-80 unknowns per point.
#pragma once
#include <Eigen/Dense>

namespace lucent::fit {

/// argmin_{x >= 0} 1/2 x^T M x - b^T x for a symmetric positive semi-definite M (the normal
/// equations A^T A, A^T y of min ||A x - y||^2). Unknowns that no data touches stay 0.
/// `start` (optional, same size) warm-starts the active set from its positive entries: a block
/// solve whose support did not change since the last sweep costs a single factorisation.
Eigen::VectorXd nnls_normal(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const Eigen::VectorXd* start = nullptr);

}  // namespace lucent::fit
