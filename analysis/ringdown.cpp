#include "analysis/ringdown.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stabnet::analysis {

RingdownFit matrixPencil(const std::vector<double>& y, double dtS, int maxOrder, double svdTolerance) {
    const auto n = static_cast<Eigen::Index>(y.size());
    if (n < 8) throw std::invalid_argument("matrixPencil: need at least 8 samples");
    if (!(dtS > 0.0)) throw std::invalid_argument("matrixPencil: sample time must be > 0");
    const Eigen::Index l = n / 3;  // pencil parameter, N/3 is the usual noise-robust choice
    Eigen::MatrixXd hankel(n - l, l + 1);
    for (Eigen::Index i = 0; i < n - l; ++i)
        for (Eigen::Index j = 0; j <= l; ++j) hankel(i, j) = y[static_cast<std::size_t>(i + j)];
    // JacobiSVD and a plain Householder QR below, not BDCSVD and a complete
    // orthogonal decomposition: for these sizes (a few hundred columns, m <=
    // maxOrder well-conditioned columns of V) the same answer, and this file
    // compiled in a third of the time (it was the longest of the build).
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(hankel, Eigen::ComputeThinV);
    const Eigen::VectorXd& sv = svd.singularValues();
    Eigen::Index m = 0;
    while (m < sv.size() && m < maxOrder && sv(m) > svdTolerance * sv(0)) ++m;
    if (m == 0) throw std::invalid_argument("matrixPencil: the signal is zero");
    const Eigen::MatrixXd v = svd.matrixV().leftCols(m);
    const Eigen::MatrixXd v1 = v.topRows(l), v2 = v.bottomRows(l);
    // Least squares V1 X = V2 (the pencil): V1 is V, orthonormal, less a row.
    const Eigen::MatrixXd pencil = v1.householderQr().solve(v2);
    const Eigen::VectorXcd z = pencil.eigenvalues();

    // Residues by least squares on the Vandermonde system.
    Eigen::MatrixXcd vander(n, m);
    for (Eigen::Index k = 0; k < n; ++k)
        for (Eigen::Index i = 0; i < m; ++i) vander(k, i) = std::pow(z(i), static_cast<double>(k));
    Eigen::VectorXcd yc = Eigen::Map<const Eigen::VectorXd>(y.data(), n).cast<std::complex<double>>();
    const Eigen::VectorXcd r = vander.colPivHouseholderQr().solve(yc);
    const Eigen::VectorXcd fitted = vander * r;

    RingdownFit fit;
    fit.order = static_cast<int>(m);
    fit.relativeError = (fitted - yc).norm() / std::max(yc.norm(), 1e-300);
    for (Eigen::Index i = 0; i < m; ++i) {
        const std::complex<double> lambda = std::log(z(i)) / dtS;
        if (lambda.imag() < -1e-12) continue;
        FittedMode mode;
        mode.lambda = lambda;
        mode.residue = r(i);
        mode.frequencyHz = lambda.imag() / (2.0 * M_PI);
        const double mag = std::abs(lambda);
        mode.dampingRatio = mag > 0.0 ? -lambda.real() / mag : 1.0;
        mode.amplitude = std::abs(r(i)) * (lambda.imag() > 1e-12 ? 2.0 : 1.0);
        fit.modes.push_back(mode);
    }
    std::sort(fit.modes.begin(), fit.modes.end(),
              [](const FittedMode& a, const FittedMode& b) { return a.amplitude > b.amplitude; });
    return fit;
}

const FittedMode* dominantOscillatoryMode(const RingdownFit& fit) {
    for (const auto& m : fit.modes)
        if (m.frequencyHz > 1e-6) return &m;  // modes are sorted by amplitude
    return nullptr;
}

}  // namespace stabnet::analysis
