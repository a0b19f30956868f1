#pragma once
// Statistics: batch statistics over several drops of one condition, and the
// tests and criteria of the diagnosis's decision.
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

// Upper tail of the chi-square distribution with dof degrees of freedom, by
// the regularised upper incomplete gamma function Q(dof / 2, x / 2).
double chi2_sf(double x, double dof);

// Ljung-Box portmanteau statistic of x over lags 1..lags (fewer for a short
// series) and its chi-square p-value: small p, x is not white.
struct LjungBox {
  double q = 0, p = 1;
  int lags = 0;
};
LjungBox ljung_box(const std::vector<double>& x, int lags);

// Akaike's information criterion with the small-sample correction for a
// least-squares fit of k parameters: sse over n residuals of which n_eff are
// independent (a filtered residual's neighbours are correlated).
double aicc(double sse, int n, double n_eff, int k);

}  // namespace pfw::ident
