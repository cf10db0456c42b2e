// The neural controller trained so that it starts where the CPSS is and can
// only get better:
//
// 1. Imitation (warm start): supervised Levenberg-Marquardt fit of the
//    controller to a lead-lag CPSS's output on recorded speed (the CPSS's
//    own past outputs in the regressor, teacher forcing).
// 2. Horizon training through the frozen identifier: from states of
//    recorded closed-loop runs, the identifier and the controller unrolled
//    `horizon` samples, discounted cost
//        J = sum_starts sum_i gamma^i [ (dw^(k+i+1) / dwScale)^2 + lambda (u(k+i) / uLimit)^2 ],
//    minimised by Levenberg-Marquardt with the Jacobian through the loop
//    (forward sensitivities: the controller's feedback of its past outputs
//    and the identifier's of its predictions included).
//    Or (gradient: plant_trajectory) the gradient of the ITAE the plant
//    itself produced, along its recorded closed-loop trajectories: the
//    states and the cost are the record's, the identifier and the
//    controller give only the derivatives (their Jacobians evaluated at the
//    recorded inputs, chained through time as above). A model whose free
//    run drifts can then still steer the controller, because it is never
//    asked where the plant goes, only how a small change would move it
//    (the idea of stochastic value gradients, Heess et al., NeurIPS 2015,
//    and of model-based iterative learning control). One Gauss-Newton step
//    per round; the plant then judges it.
// 3. KeepIfBetter: an update is kept only when a cost measured on the plant
//    (the orchestrator's closed-loop runs) is lower than the best so far.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "stabilizers/ann/free_run_training.h"
#include "stabilizers/ann/narx_identifier.h"
#include "stabilizers/ann/neural_controller.h"
#include "stabilizers/lead_lag_pss.h"

namespace stabnet::stabilizers::ann {

struct ImitationReport {
    LmResult lm;
    std::size_t samples = 0;
    // The controller run on its own past outputs against the CPSS on the
    // held-out last 15 % of each record's samples: NRMSE of u, pooled over
    // the records (squared errors over the CPSS output's variation).
    double heldOutNrmse = 0.0;
};

// Fits `controller` (weights initialised by the caller) to the CPSS at the
// records' sample time (= the controller's).
ImitationReport imitateLeadLag(NeuralController& controller, const std::vector<Dataset>& records, const LeadLagPssParams& cpss,
                               const LmSettings& lm);

// Speed records for the imitation alone, no plant in them: decaying swings
// (each `episodeS` long, starting at 0) of random frequency in [lowHz,
// highHz], amplitude log-uniform in [peakPu / 20, peakPu] and decay
// 0.2-1.5 1/s, on a slow random offset within +-0.1 peakPu (as after a load
// step). A CPSS's output is
// a function of the speed alone, so the map the imitation fits can be
// sampled where the plant's records are thin: the large swings that drive
// the CPSS into its limits. Seeded: the same seed gives the same records.
Dataset swingRecord(double sampleTimeS, int episodes, double episodeS, double peakPu, double lowHz, double highHz,
                    std::uint64_t seed);

// u NRMSE of the controller (own past outputs fed back) against the CPSS on
// the record's speed, samples [first, last).
double imitationError(const NeuralController& controller, const Dataset& record, const LeadLagPssParams& cpss,
                      std::size_t first, std::size_t last);

struct HorizonSettings {
    int horizon = 30;          // samples (at Ts); at least one swing period
    double discount = 0.97;    // gamma
    double effortWeight = 0.01;  // lambda
    int startStride = 2;       // a start every this many samples in the segments
    double startSpanS = 6.0;   // starts within this time from a segment's beginning
    // Weight each predicted sample by its time since the disturbance (the
    // start of its segment), as ITAE weights the plant's response: the
    // damping of the tail counts, where the identifier is most accurate,
    // more than the first swing, where the output saturates anyway.
    bool timeWeighted = true;
    // A start is used only where the identifier, run free with the current
    // controller from it, reproduces the record (made with that controller)
    // over the horizon: rms speed error <= trustRatio x the record's rms
    // speed deviation + trustFloorPu. Elsewhere the identifier is out of its
    // depth, and the optimiser would tune the controller to the model's
    // error rather than to the plant.
    double trustRatio = 0.3;
    double trustFloorPu = 2e-4;
    // Where the gradient comes from (above): the identifier's free runs from
    // the records' states (the default), or the plant's own trajectories.
    enum class Gradient { IdentifierRollout, PlantTrajectory };
    Gradient gradient = Gradient::IdentifierRollout;
    // plant_trajectory: the Gauss-Newton step's damping, relative to J'J's
    // diagonal ((J'J + damping diag(J'J)) step = J'e, Marquardt's scaling):
    // the Jacobian is a model's, so the step is kept short of the full one.
    double trajectoryDamping = 1.0;
    // plant_trajectory: a step the plant refuses is tried again shorter,
    // along the same direction (halve) or with 4 x the damping (damp: the
    // step turns toward the gradient as it shortens, as a trust region's).
    bool backtrackByDamping = false;
    // plant_trajectory: the ITAE integrand t |dw| is written as a weighted
    // square, w dw^2 with w = t Ts / max(|dw|, itaeFloorPu), the weights taken
    // at the recorded dw (iteratively reweighted least squares, as `stabnet
    // bound` does): the floor keeps a zero crossing from weighing without bound.
    double itaeFloorPu = 1e-5;
    // plant_trajectory: the sensitivities restart at zero every this many
    // samples (0: only at each segment's start), so a residual sees the
    // weights' effect over at most one window (truncated, as truncated
    // BPTT): where the linearised loop along the record is unstable, the
    // chained Jacobians grow without bound over a whole segment.
    int trajectoryWindow = 0;
    LmSettings lm = [] {
        LmSettings s;
        s.maxEpochs = 8;
        s.maxValidationFailures = 1000;  // no validation set: the plant decides (KeepIfBetter)
        return s;
    }();
};

// Closed-loop records of the plant at Ts (u: what the controller applied),
// with the segments where starts may lie (after each disturbance is cleared).
struct HorizonRecord {
    Dataset data;
    std::vector<Segment> segments;
    // When the record's ITAE starts counting (its first disturbance), s;
    // NaN: the first segment's first sample. Used by plant_trajectory.
    double itaeFromS = std::numeric_limits<double>::quiet_NaN();
};

struct HorizonReport {
    LmResult lm;
    // identifier_rollout: start states; plant_trajectory: recorded samples in the cost.
    std::size_t starts = 0, untrustedStarts = 0;
    // identifier_rollout: J / starts, model-predicted. plant_trajectory: the
    // records' ITAE surrogate (pu s^2, over the segments) before, and after
    // the step as its linearisation predicts it.
    double costBefore = 0.0, costAfter = 0.0;
};

class HorizonTrainer {
public:
    HorizonTrainer(const NarxIdentifier& identifier, NeuralController& controller, HorizonSettings settings,
                   std::vector<HorizonRecord> records);
    std::size_t starts() const { return starts_.size(); }
    std::size_t untrustedStarts() const { return untrusted_; }
    // J at the controller's current weights; with jtj/jte not null, J'J and J'e;
    // with residuals not null, the residuals e themselves (speed and effort
    // of each predicted sample in turn).
    double cost(Eigen::MatrixXd* jtj, Eigen::VectorXd* jte, std::vector<double>* residuals = nullptr) const;
    // plant_trajectory: the records' ITAE surrogate sum w dw^2 (weights at the
    // recorded dw) and, with jtj/jte not null, J'J and J'e with J the
    // derivative of sqrt(w) dw along the recorded trajectories (the
    // controller's output recomputed from the recorded inputs for its
    // derivative; the recorded output is what enters the histories).
    double trajectoryCost(Eigen::MatrixXd* jtj, Eigen::VectorXd* jte) const;
    // identifier_rollout: Levenberg-Marquardt from the current weights for
    // settings.lm.maxEpochs. plant_trajectory: one damped Gauss-Newton step,
    // its damping trajectoryDamping x dampingFactor.
    HorizonReport train(double dampingFactor = 1.0);

private:
    struct Start {
        std::size_t record, sample;
        double sinceDisturbanceS = 0.0;  // at the start sample
    };
    const NarxIdentifier& ni_;
    NeuralController& nc_;
    HorizonSettings s_;
    std::vector<HorizonRecord> records_;
    std::vector<std::vector<double>> speedIn_;  // per record: the controller's speed input at each sample
    std::vector<std::vector<double>> powerIn_;  // per record: its power input (empty without one)
    std::vector<Start> starts_;
    std::size_t untrusted_ = 0;
    std::size_t trajectorySamples_ = 0;  // plant_trajectory: recorded samples in the cost
    // plant_trajectory: J'J, J'e and the cost along the records, and the
    // weights they were computed at (a backtrack with more damping solves
    // again from the same weights without computing them again).
    struct NormalEquations {
        Eigen::VectorXd at;
        Eigen::MatrixXd jtj;
        Eigen::VectorXd jte;
        double cost = 0.0;
    };
    NormalEquations along_;
    int history_ = 1;
    // The predicted speed of a free run with the current controller from a start.
    std::vector<double> rollout(const Start& s) const;
};

// The rule that training never makes the PSS worse than where it started:
// an offered candidate replaces the best only with a finite, lower cost.
class KeepIfBetter {
public:
    KeepIfBetter(Eigen::VectorXd start, double startCost);
    bool offer(const Eigen::VectorXd& candidate, double cost);  // true: kept
    const Eigen::VectorXd& best() const { return best_; }
    double bestCost() const { return bestCost_; }
    int accepted() const { return accepted_; }
    int rejected() const { return rejected_; }

private:
    Eigen::VectorXd best_;
    double bestCost_;
    int accepted_ = 0, rejected_ = 0;
};

}  // namespace stabnet::stabilizers::ann
