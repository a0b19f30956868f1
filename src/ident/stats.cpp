#include "ident/stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "common/units.hpp"

namespace pfw::ident {

Summary summarize(const std::vector<double>& x) {
  Summary s;
  s.n = int(x.size());
  if (x.empty()) return s;
  for (double v : x) s.mean += v;
  s.mean /= double(x.size());
  if (x.size() > 1) {
    double ss = 0.0;
    for (double v : x) ss += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(ss / double(x.size() - 1));
  }
  s.lo_2sigma = s.mean - 2.0 * s.sd;
  s.hi_2sigma = s.mean + 2.0 * s.sd;
  return s;
}

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

double normal_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("normal_quantile needs 0 < p < 1");
  // P. J. Acklam (2003), "An algorithm for computing the inverse normal
  // cumulative distribution function"; relative error < 1.15e-9 before refinement.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double plow = 0.02425;
  double x;
  if (p < plow) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - plow) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  // One Halley step on Phi(x) - p (Acklam's suggested refinement).
  const double e = normal_cdf(x) - p;
  const double u = e * std::sqrt(units::kTwoPi) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

namespace {
double poly(const double* c, int n, double x) {
  double r = 0.0;
  for (int i = n - 1; i >= 0; --i) r = r * x + c[i];
  return r;
}
}  // namespace

ShapiroWilk shapiro_wilk(std::vector<double> x) {
  const std::size_t n = x.size();
  if (n < 3 || n > 5000) throw std::invalid_argument("Shapiro-Wilk needs 3 to 5000 values");
  std::sort(x.begin(), x.end());
  if (x.back() - x.front() <= 0.0) throw std::invalid_argument("Shapiro-Wilk: all values equal");
  // Coefficients of AS R94 (Royston 1995, Table 1 and the published code).
  static const double c1[] = {0.0, 0.221157, -0.147981, -2.07119, 4.434685, -2.706056};
  static const double c2[] = {0.0, 0.042981, -0.293762, -1.752461, 5.682633, -3.582633};
  static const double c3[] = {0.544, -0.39978, 0.025054, -6.714e-4};
  static const double c4[] = {1.3822, -0.77857, 0.062767, -0.0020322};
  static const double c5[] = {-1.5861, -0.31082, -0.083751, 0.0038915};
  static const double c6[] = {-0.4803, -0.082676, 0.0030302};
  const double an = double(n);
  std::vector<double> a(n);
  if (n == 3) {
    a[0] = -std::sqrt(0.5);
    a[1] = 0.0;
    a[2] = std::sqrt(0.5);
  } else {
    std::vector<double> m(n);
    double ssm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      m[i] = normal_quantile((double(i + 1) - 0.375) / (an + 0.25));
      ssm += m[i] * m[i];
    }
    const double u = 1.0 / std::sqrt(an);
    const double rs = std::sqrt(ssm);
    const double an_ = poly(c1, 6, u) + m[n - 1] / rs;  // a_n
    double phi;
    std::size_t i1;
    if (n > 5) {
      const double an1 = poly(c2, 6, u) + m[n - 2] / rs;  // a_{n-1}
      phi = (ssm - 2 * m[n - 1] * m[n - 1] - 2 * m[n - 2] * m[n - 2]) / (1 - 2 * an_ * an_ - 2 * an1 * an1);
      a[n - 2] = an1;
      a[1] = -an1;
      i1 = 2;
    } else {
      phi = (ssm - 2 * m[n - 1] * m[n - 1]) / (1 - 2 * an_ * an_);
      i1 = 1;
    }
    a[n - 1] = an_;
    a[0] = -an_;
    for (std::size_t i = i1; i < n - i1; ++i) a[i] = m[i] / std::sqrt(phi);
  }
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= an;
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    num += a[i] * x[i];
    den += (x[i] - mean) * (x[i] - mean);
  }
  ShapiroWilk res;
  res.w = std::min(1.0, num * num / den);
  if (n == 3) {
    const double pi6 = 6.0 / units::kPi, stqr = units::kPi / 3.0;  // asin(sqrt(3/4))
    res.p = std::max(0.0, pi6 * (std::asin(std::sqrt(res.w)) - stqr));
    return res;
  }
  double y = std::log(1.0 - res.w);
  double mu, s;
  if (n <= 11) {
    const double gamma = -2.273 + 0.459 * an;
    if (y >= gamma) {
      res.p = 1e-99;  // AS R94's value for W beyond the approximation's range
      return res;
    }
    y = -std::log(gamma - y);
    mu = poly(c3, 4, an);
    s = std::exp(poly(c4, 4, an));
  } else {
    const double ln = std::log(an);
    mu = poly(c5, 4, ln);
    s = std::exp(poly(c6, 3, ln));
  }
  res.p = 1.0 - normal_cdf((y - mu) / s);
  return res;
}

namespace {
// Regularised upper incomplete gamma Q(a, x) (series below a + 1, Lentz's
// continued fraction above; Numerical Recipes 3rd ed., Sec. 6.2).
double gamma_q(double a, double x) {
  if (x <= 0) return 1.0;
  const double lg = std::lgamma(a);
  if (x < a + 1) {
    double sum = 1.0 / a, del = sum, ap = a;
    for (int n = 0; n < 1000; ++n) {
      ap += 1;
      del *= x / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * 1e-15) break;
    }
    return std::max(0.0, 1.0 - sum * std::exp(-x + a * std::log(x) - lg));
  }
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - lg) * h;
}
}  // namespace

double chi2_sf(double x, double dof) { return x <= 0 ? 1.0 : gamma_q(0.5 * dof, 0.5 * x); }

LjungBox ljung_box(const std::vector<double>& x, int lags) {
  LjungBox lb;
  const std::size_t n = x.size();
  lb.lags = std::min(lags, int(n) - 2);
  if (lb.lags < 1) return lb;
  double m = 0;
  for (double v : x) m += v;
  m /= double(n);
  double c0 = 0;
  for (double v : x) c0 += (v - m) * (v - m);
  if (!(c0 > 0)) return lb;
  double q = 0;
  for (int k = 1; k <= lb.lags; ++k) {
    double ck = 0;
    for (std::size_t i = std::size_t(k); i < n; ++i) ck += (x[i] - m) * (x[i - std::size_t(k)] - m);
    const double r = ck / c0;
    q += r * r / double(n - std::size_t(k));
  }
  lb.q = double(n) * double(n + 2) * q;
  lb.p = chi2_sf(lb.q, lb.lags);
  return lb;
}

double aicc(double sse, int n, double n_eff, int k) {
  const double ms = std::max(sse / double(n), std::numeric_limits<double>::min());
  const double denom = std::max(1.0, n_eff - k - 1);
  return n_eff * std::log(ms) + 2.0 * k + 2.0 * k * (k + 1) / denom;
}

}  // namespace pfw::ident
