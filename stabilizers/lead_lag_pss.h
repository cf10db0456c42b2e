// The conventional lead-lag PSS as a sampled (digital) stabilizer: the same
// block diagram as the plant's embedded continuous CPSS, each stage
// discretised by the bilinear transform at the exchange step h.
// Input: speed deviation dw (pu) sampled at step k; output UPSS(k) (pu),
// held by the plant over [k h, (k+1) h).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "control/blocks.h"
#include "control/discrete_state_space.h"
#include "control/lead_lag_pss_params.h"

namespace stabnet::stabilizers {

// The stabilizer's parameters are the lead-lag chain's (control/).
using control::LeadLagPssParams;
using control::validated;

class LeadLagPss {
public:
    LeadLagPss(const LeadLagPssParams& p, double stepS)
        : p_(validated(p)),
          washout_(control::Washout(p.tWashoutS), stepS),
          stage1_(control::LeadLag(p.t1S, p.t2S), stepS),
          stage2_(control::LeadLag(p.t3S, p.t4S), stepS),
          stepS_(stepS) {
        if (!(stepS > 0.0)) throw std::invalid_argument("LeadLagPss: step must be > 0");
        reset();
    }
    // Rest state at rated speed.
    void reset() {
        washout_.reset(0.0);
        stage1_.reset(0.0);
        stage2_.reset(0.0);
    }
    // The small-signal model of step() around the rest state (input dw,
    // output UPSS): the gain, the washout and the lead-lags in series, each
    // the state-space form of the same bilinear stage. The limiter is left
    // out: it is inactive for small signals around UPSS = 0.
    control::DiscreteStateSpace smallSignalModel() const {
        using control::series, control::stateSpace;
        control::DiscreteStateSpace s =
            series(control::staticGain(p_.gain), stateSpace(control::Washout(p_.tWashoutS), stepS_, "pss_washout"));
        s = series(s, stateSpace(control::LeadLag(p_.t1S, p_.t2S), stepS_, "pss_leadlag1"));
        s = series(s, stateSpace(control::LeadLag(p_.t3S, p_.t4S), stepS_, "pss_leadlag2"));
        s.sampleTimeS = stepS_;
        return s;
    }
    double step(double dwPu) {
        if (!std::isfinite(dwPu)) throw std::invalid_argument("LeadLagPss: speed deviation is not finite");
        const double y = stage2_.step(stage1_.step(washout_.step(p_.gain * dwPu)));
        return std::clamp(y, p_.vsMinPu, p_.vsMaxPu);
    }

private:
    LeadLagPssParams p_;
    control::DiscreteWashout washout_;
    control::DiscreteLeadLag stage1_, stage2_;
    double stepS_;
};

}  // namespace stabnet::stabilizers
