#include "perturbed_starts.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <complex>
#include <cstddef>

#include "arma_transform.hpp"

namespace model_identifier {
namespace {

using Complex = std::complex<double>;

// The inverse roots of 1 + c_1 z + ... + c_n z^n (the eigenvalues of its
// companion matrix): the polynomial is prod (1 - lambda_i z).
std::vector<Complex> inverse_roots(std::span<const double> c) {
  const Eigen::Index n = static_cast<Eigen::Index>(c.size());
  if (n == 0) return {};
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) companion(0, j) = -c[static_cast<std::size_t>(j)];
  for (Eigen::Index i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
  const Eigen::VectorXcd roots = companion.eigenvalues();
  return std::vector<Complex>(roots.data(), roots.data() + n);
}

// c_1..c_n of prod (1 - lambda_i z); the roots come in conjugate pairs, so
// the imaginary parts are rounding.
std::vector<double> from_inverse_roots(const std::vector<Complex>& roots) {
  std::vector<Complex> poly{1.0};
  for (const Complex& r : roots) {
    poly.push_back(0.0);
    for (std::size_t i = poly.size() - 1; i > 0; --i) poly[i] -= r * poly[i - 1];
  }
  std::vector<double> out;
  for (std::size_t i = 1; i < poly.size(); ++i) out.push_back(poly[i].real());
  return out;
}

std::vector<double> negated(std::span<const double> v) {
  std::vector<double> out(v.begin(), v.end());
  for (double& x : out) x = -x;
  return out;
}

bool is_real(Complex root) { return std::abs(root.imag()) <= 1e-12; }

// Replaces roots[i] (and, when complex, its conjugate) by `to` (and its
// conjugate); `to` is real where roots[i] is.
void replace_root(std::vector<Complex>& roots, std::size_t i, Complex to) {
  const Complex was = roots[i];
  roots[i] = to;
  if (!is_real(was)) {
    std::size_t partner = roots.size();
    double best = 1e300;
    for (std::size_t j = 0; j < roots.size(); ++j) {
      if (j == i) continue;
      const double d = std::abs(roots[j] - std::conj(was));
      if (d < best) best = d, partner = j;
    }
    if (partner < roots.size()) roots[partner] = std::conj(to);
  }
}

}  // namespace

std::vector<ArmaStart> perturbed_starts(std::span<const double> ar, std::span<const double> ma) {
  // phi: 1 - phi_1 z - ..., theta: 1 + theta_1 z + ...
  std::vector<Complex> ar_roots = inverse_roots(negated(ar));
  std::vector<Complex> ma_roots = inverse_roots(ma);
  std::vector<ArmaStart> starts;
  auto add = [&](const std::vector<Complex>& a, const std::vector<Complex>& m, const char* label) {
    ArmaStart s{from_inverse_roots(a), from_inverse_roots(m), label};
    for (double& v : s.ar) v = -v;
    if (!is_stationary(s.ar) || !is_stationary(negated(s.ma))) return;
    starts.push_back(std::move(s));
  };
  // The closest AR / MA pair.
  std::size_t best_i = 0, best_j = 0;
  double closest = kCancellingDistance;
  for (std::size_t i = 0; i < ar_roots.size(); ++i)
    for (std::size_t j = 0; j < ma_roots.size(); ++j)
      if (const double d = std::abs(ar_roots[i] - ma_roots[j]); d < closest)
        closest = d, best_i = i, best_j = j;
  if (closest < kCancellingDistance) {
    // Where a pair, the midpoint; where either root is real (the other then
    // has no conjugate to move with it), the real part of it.
    Complex pair = 0.5 * (ar_roots[best_i] + ma_roots[best_j]);
    if (is_real(ar_roots[best_i]) || is_real(ma_roots[best_j])) pair = pair.real();
    for (const auto& [to, label] :
         {std::pair<Complex, const char*>{0.0, "restart: cancelling roots removed"},
          std::pair<Complex, const char*>{-pair, "restart: cancelling roots reflected"}}) {
      std::vector<Complex> a = ar_roots, m = ma_roots;
      replace_root(a, best_i, to);
      replace_root(m, best_j, to);
      add(a, m, label);
    }
  }
  // The root nearest the unit circle, moved along its ray.
  std::vector<Complex>* near = nullptr;
  std::size_t near_i = 0;
  double largest = kNearUnitCircle;
  for (auto* roots : {&ar_roots, &ma_roots})
    for (std::size_t i = 0; i < roots->size(); ++i)
      if (std::abs((*roots)[i]) >= largest)
        largest = std::abs((*roots)[i]), near = roots, near_i = i;
  if (near) {
    // Both sides of the fold: pulled inside to 0.9, and pushed towards
    // the circle to a tenth of its distance from it, where the supremum
    // may lie on the circle itself with a dip before it (an MA(1) without
    // a mean of a record at -50 has a local maximum at theta 0.9887 and
    // rises on to theta -> 1, 0.22 units higher).
    for (const auto& [modulus, label] :
         {std::pair<double, const char*>{0.9, "restart: root near the unit circle pulled inside"},
          std::pair<double, const char*>{1.0 - (1.0 - largest) / 10,
                                         "restart: root near the unit circle pushed towards it"}}) {
      std::vector<Complex> a = ar_roots, m = ma_roots;
      std::vector<Complex>& which = near == &ar_roots ? a : m;
      replace_root(which, near_i, which[near_i] * (modulus / std::abs(which[near_i])));
      add(a, m, label);
    }
  }
  return starts;
}

}  // namespace model_identifier
