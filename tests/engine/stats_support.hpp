// Statistics shared by the tests of random draws (header only).
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

namespace crushbox::testing {

// One-sample Kolmogorov–Smirnov statistic D = sup |F_n − F| of a sample against a CDF.
template <class Cdf>
double ks_statistic(std::vector<double> x, Cdf cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, (i + 1) / n - f, f - i / n});
  }
  return d;
}

// Critical D at α = 0.001: K_α = √(−½ ln(α/2)) = 1.9495, with Stephens' finite-n
// correction D·(√n + 0.12 + 0.11/√n) ≤ K_α (≈ 1.949/√n for large n).
inline double ks_critical_001(std::size_t n) {
  const double sn = std::sqrt(static_cast<double>(n));
  return std::sqrt(-0.5 * std::log(0.001 / 2.0)) / (sn + 0.12 + 0.11 / sn);
}

}  // namespace crushbox::testing
