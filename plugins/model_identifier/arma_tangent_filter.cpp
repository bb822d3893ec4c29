#include "arma_tangent_filter.hpp"

#include <array>
#include <utility>

#include "arma_filter_step.hpp"

namespace model_identifier::arma_filter {
namespace {

using detail::Filter;
using detail::Mat;
using detail::Phase;

// P_0 and its derivatives: P = T P T' + R R' differentiated along tangent
// j is dP = T dP T' + dT P T' + T P dT' + dR R' + R dR', the same Lyapunov
// equation with another right-hand side, solved with the same LU.
template <int R>
void stationary_covariance_tangents(const TangentSystem& s, Dual (&p0)[R][R]) {
  System values;
  values.r = R;
  values.noise = s.noise;
  for (int i = 0; i < R; ++i) values.phi[i] = s.phi[i].v, values.sel[i] = s.sel[i].v;
  const detail::LyapunovSolver solver(values);
  const Mat t = detail::companion(values);
  Mat dt = Mat::Zero(R, R), dr(R, 1), sel(R, 1);
  for (int i = 0; i < R; ++i) sel(i, 0) = values.sel[i];
  // The plain filter's P_0, to the bit.
  const Mat p = stationary_covariance(values, solver);
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < R; ++j) p0[i][j] = Dual(p(i, j));
  const Mat tp = t * p;
  for (int k = 0; k < kTangents; ++k) {
    bool zero = true;
    for (int i = 0; i < R; ++i) {
      dt(i, 0) = s.phi[i].d[k];
      dr(i, 0) = s.sel[i].d[k];
      zero = zero && dt(i, 0) == 0 && dr(i, 0) == 0;
    }
    if (zero) continue;  // a spare tangent
    const Mat dtpt = dt * tp.transpose();
    const Mat drr = dr * sel.transpose();
    const Mat rhs = dtpt + dtpt.transpose() + drr + drr.transpose();
    const Mat dp = solver.solve(rhs);
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < R; ++j) p0[i][j].d[k] = dp(i, j);
  }
}

template <int R>
SumsOf<Dual> run_tangent(const TangentSystem& s, std::span<const double> y, double shift,
                         bool ones) {
  const std::size_t n = y.size();
  Dual p0[R][R];
  stationary_covariance_tangents<R>(s, p0);
  Filter<R, Dual> f;
  f.start(s, p0, n);
  f.riccati(y, shift, ones, nullptr, nullptr);
  std::size_t steady_from = f.phase == Phase::kSteady ? f.next : n;
  while (f.phase != Phase::kDone && f.next < n) {
    const Phase before = f.phase;
    f.step(y, shift, ones, nullptr, nullptr);
    if (before == Phase::kChandrasekhar && f.phase == Phase::kSteady) steady_from = f.next;
  }
  return f.finish(n, steady_from, nullptr);
}

using TangentFn = SumsOf<Dual> (*)(const TangentSystem&, std::span<const double>, double, bool);

template <int... Rs>
constexpr auto make_table(std::integer_sequence<int, Rs...>) {
  return std::array<TangentFn, sizeof...(Rs)>{&run_tangent<Rs + 1>...};
}
constexpr auto kTangentFilters = make_table(std::make_integer_sequence<int, kMaxState>{});

}  // namespace

SumsOf<Dual> run_tangent_filter(const TangentSystem& s, std::span<const double> y, double shift,
                                bool ones) {
  return kTangentFilters[static_cast<std::size_t>(s.r - 1)](s, y, shift, ones);
}

}  // namespace model_identifier::arma_filter
