#include "sparse_quintic.hpp"

#include <cmath>
#include <limits>

namespace slipstep::dynamics::detail {
namespace {

// One root of a function monotone on [x0, x1] with f(x0), f(x1) of opposite signs.
double monotoneRoot(double a, double b, double c, double x0, double x1, double f0) {
  auto f = [&](double r) { const double r2 = r * r; return (a * r2 * r2 + b) * r + c; };
  auto df = [&](double r) { const double r2 = r * r; return 5.0 * a * r2 * r2 + b; };
  const double eps = std::numeric_limits<double>::epsilon();
  double lo = x0, hi = x1;
  const bool f_lo_negative = f0 < 0.0;
  double x = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const double fx = f(x);
    if (fx == 0.0) return x;
    if ((fx < 0.0) == f_lo_negative) lo = x; else hi = x;
    if (hi - lo <= 4.0 * eps * hi) return 0.5 * (lo + hi);
    const double d = df(x);
    double xn = (d != 0.0) ? x - fx / d : lo;  // force a bisection below if d == 0
    if (!(xn > lo && xn < hi)) xn = 0.5 * (lo + hi);
    if (std::fabs(xn - x) <= 2.0 * eps * std::fabs(x)) return xn;
    x = xn;
  }
  return x;
}

}  // namespace

int sparseQuinticRoots(double a, double b, double c, double lo, double hi, double out[2]) {
  auto f = [&](double r) { const double r2 = r * r; return (a * r2 * r2 + b) * r + c; };
  double cuts[3] = {lo, hi, hi};
  int ncuts = 2;
  if (a != 0.0) {
    const double q = -b / (5.0 * a);
    if (q > 0.0) {
      const double rs = std::sqrt(std::sqrt(q));
      if (rs > lo && rs < hi) { cuts[1] = rs; cuts[2] = hi; ncuts = 3; }
    }
  }
  int n = 0;
  double f_prev = f(cuts[0]);
  for (int i = 0; i + 1 < ncuts; ++i) {
    const double f_next = f(cuts[i + 1]);
    if ((f_prev < 0.0 && f_next > 0.0) || (f_prev > 0.0 && f_next < 0.0)) {
      out[n++] = monotoneRoot(a, b, c, cuts[i], cuts[i + 1], f_prev);
    } else if (f_next == 0.0 && i + 2 < ncuts) {
      out[n++] = cuts[i + 1];  // a root exactly at the interior cut
    }
    f_prev = f_next;
  }
  return n;
}

}  // namespace slipstep::dynamics::detail
