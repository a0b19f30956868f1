#pragma once
// Variable projection for the starts of the fits: a filtered model is linear
// in the amplitudes of its basis signals (filtfilt is linear), so on a grid
// over the nonlinear parameters (a mode's frequency and damping) the linear
// ones are solved exactly by least squares. timefit's start and the
// diagnosis's starts (docs/diagnosis.md) are grids of this kind.
#include <Eigen/Dense>
#include <vector>

#include "signal/butterworth.hpp"

namespace pfw::ident {

// Point j of n log-spaced frequencies from 1 Hz to fmax_hz.
double log_grid_hz(double fmax_hz, int j, int n);

// A decaying mode's basis over n samples, zero before sample n0 and, at
// t = (i - n0) dt after it, exp(-zeta wn t) cos(wd t) and exp(-zeta wn t) sin(wd t).
void decaying_mode_basis(double fn_hz, double zeta, std::size_t n, std::size_t n0, double dt_s,
                         std::vector<double>& cos_part, std::vector<double>& sin_part);

// target - filtfilt(fixed): what the basis signals are fitted to, fixed being
// the model's part without a linear parameter (its levels before impact).
std::vector<double> minus_filtered(const signal::Sos& sos, const std::vector<double>& target,
                                   const std::vector<double>& fixed);

struct Projection {
  Eigen::VectorXd coef;  // one per basis signal, in their order
  double sse = 0;        // sum of squares left over the rows
};
// Least squares of y on the filtered basis signals over the samples `rows`
// (every sample when rows is empty).
Projection project_filtered(const std::vector<const std::vector<double>*>& filtered_basis,
                            const std::vector<double>& y, const std::vector<std::size_t>& rows);

}  // namespace pfw::ident
