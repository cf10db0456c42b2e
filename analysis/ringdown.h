// Fit of a ringdown (free response) to a sum of damped exponentials by the
// matrix pencil method (Hua & Sarkar, IEEE Trans. ASSP 38(5), 1990):
//   y[k] ~ sum_i R_i z_i^k,  z_i = exp(lambda_i dt).
// Used to compare simulated responses with the eigenvalues of modal
// analysis and to measure the damping a stabilizer achieves.
#pragma once

#include <complex>
#include <vector>

namespace stabnet::analysis {

struct FittedMode {
    std::complex<double> lambda;   // 1/s
    std::complex<double> residue;  // complex amplitude at the first sample
    double frequencyHz = 0.0;
    double dampingRatio = 1.0;
    double amplitude = 0.0;        // |R| (twice that for a conjugate pair's real signal)
};

struct RingdownFit {
    std::vector<FittedMode> modes;  // each conjugate pair once (imag >= 0)
    double relativeError = 0.0;     // ||y - fit|| / ||y||
    int order = 0;                  // number of exponentials used
};

// maxOrder bounds the number of exponentials; singular values below
// svdTolerance * largest are treated as noise.
RingdownFit matrixPencil(const std::vector<double>& y, double dtS, int maxOrder = 10, double svdTolerance = 1e-7);

// The oscillatory mode with the largest amplitude, or nullptr.
const FittedMode* dominantOscillatoryMode(const RingdownFit& fit);

}  // namespace stabnet::analysis
