#include "stabilizers/ann/least_squares.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace stabnet::stabilizers::ann {

LmResult minimiseLevenbergMarquardt(LeastSquaresProblem& problem, const LmSettings& s,
                                    const std::function<void(const LmEpoch&)>& onEpoch) {
    if (!(s.mu > 0.0) || !(s.muIncrease > 1.0) || !(s.muDecrease > 0.0 && s.muDecrease < 1.0) || s.maxEpochs < 0)
        throw std::invalid_argument("Levenberg-Marquardt: invalid settings");
    const double count = std::max(1.0, problem.residualCount());
    Eigen::VectorXd p = problem.parameters();
    const Eigen::Index np = p.size();
    Eigen::MatrixXd jtj(np, np), lhs(np, np);
    Eigen::VectorXd jte(np), step(np), trial(np);
    Eigen::LDLT<Eigen::MatrixXd> ldlt(np);  // kept: no allocation per trial
    double cost = problem.evaluate(&jtj, &jte);
    if (!std::isfinite(cost)) throw std::invalid_argument("Levenberg-Marquardt: the starting cost is not finite");
    double v0 = problem.validationCost();
    const bool earlyStopping = std::isfinite(v0);
    double bestValidation = earlyStopping ? v0 : cost;
    Eigen::VectorXd best = p;
    double mu = s.mu;
    int bestEpoch = 0, failures = 0;
    LmResult r;
    r.stopReason = "maximum epochs reached";
    for (int epoch = 1; epoch <= s.maxEpochs; ++epoch) {
        const double gradNorm = 2.0 * jte.norm() / count;
        if (cost / count <= s.goalMse) {
            r.stopReason = "performance goal met";
            break;
        }
        if (gradNorm < s.minGradient) {
            r.stopReason = "minimum gradient reached";
            break;
        }
        bool improved = false;
        double cost2 = cost;
        while (mu <= s.muMax) {
            lhs = jtj;
            lhs.diagonal().array() += mu;
            ldlt.compute(lhs);
            step = ldlt.solve(jte);
            if (step.allFinite()) {
                trial = p + step;
                problem.setParameters(trial);
                cost2 = problem.evaluate(nullptr, nullptr);
                if (std::isfinite(cost2) && cost2 < cost) {
                    p += step;
                    mu *= s.muDecrease;
                    improved = true;
                    break;
                }
            }
            mu *= s.muIncrease;
        }
        if (!improved) {
            problem.setParameters(p);
            r.stopReason = "maximum mu reached";
            r.epochs = epoch;
            break;
        }
        cost = problem.evaluate(&jtj, &jte);
        r.epochs = epoch;
        const double validation = earlyStopping ? problem.validationCost() : cost;
        if (onEpoch) onEpoch({epoch, cost / count, earlyStopping ? validation : cost / count, mu, gradNorm});
        if (!earlyStopping || validation < bestValidation) {
            bestValidation = validation;
            best = p;
            bestEpoch = epoch;
            failures = 0;
        } else if (++failures >= s.maxValidationFailures) {
            r.stopReason = "validation stop (" + std::to_string(failures) + " increases)";
            break;
        }
    }
    if (!earlyStopping) best = p;
    problem.setParameters(best);
    r.bestEpoch = earlyStopping ? bestEpoch : r.epochs;
    r.trainMse = problem.evaluate(nullptr, nullptr) / count;
    r.validationMse = earlyStopping ? problem.validationCost() : r.trainMse;
    return r;
}

}  // namespace stabnet::stabilizers::ann
