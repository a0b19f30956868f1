#pragma once
// Batch statistics over several drops of one condition.
#include <vector>

namespace pfw::ident {

struct Summary {
  int n = 0;
  double mean = 0, sd = 0;  // sd with n - 1 (the sample standard deviation)
  double lo_2sigma = 0, hi_2sigma = 0;  // mean -/+ 2 sd: the thesis's Fig. 4-9 intervals
};
Summary summarize(const std::vector<double>& x);

struct ShapiroWilk {
  double w = 0;
  double p = 0;
};
// Shapiro-Wilk W and its p-value by Royston's approximation, algorithm AS R94
// (Royston 1995, Appl. Statist. 44(4):547-551), valid for 3 <= n <= 5000 - the
// same algorithm as scipy.stats.shapiro. Throws std::invalid_argument outside
// that range or for constant data.
ShapiroWilk shapiro_wilk(std::vector<double> x);

// Standard normal CDF and its inverse (Acklam's rational approximation,
// refined by one Halley step to ~1e-15).
double normal_cdf(double z);
double normal_quantile(double p);

}  // namespace pfw::ident
