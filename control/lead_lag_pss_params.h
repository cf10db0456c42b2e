// Parameters of the conventional lead-lag PSS (CPSS), shared by the
// continuous form embedded in the plant's ODE (plant/pss/) and the sampled
// stabilizer (stabilizers/), so they live with the blocks both are built of:
//
//   UPSS = clamp( K * sTw/(1+sTw) * (1+sT1)/(1+sT2) * (1+sT3)/(1+sT4) * dw , VSmin, VSmax )
//
// Input: rotor speed deviation dw, pu. A stage with T1 = T2 = 0 is unity.
#pragma once

#include "common/param_error.h"

namespace stabnet::control {

struct LeadLagPssParams {
    double gain = 9.5;       // K (Kundur's KSTAB), pu/pu
    double tWashoutS = 1.4;  // Tw, s
    double t1S = 0.154;      // T1, first lead, s
    double t2S = 0.033;      // T2, first lag, s
    double t3S = 0.0;        // T3, second lead, s
    double t4S = 0.0;        // T4, second lag, s
    double vsMaxPu = 0.1;    // VSmax, pu
    double vsMinPu = -0.1;   // VSmin, pu

    void validate() const {
        requireNonNegative("K", gain);
        requirePositive("Tw", tWashoutS);
        requireNonNegative("T1", t1S);
        requireNonNegative("T2", t2S);
        requireNonNegative("T3", t3S);
        requireNonNegative("T4", t4S);
        if (t2S == 0.0 && t1S != 0.0) throw ParamError("T2", "must be > 0 when T1 is given");
        if (t4S == 0.0 && t3S != 0.0) throw ParamError("T4", "must be > 0 when T3 is given");
        requireLess("VSmin", vsMinPu, "VSmax", vsMaxPu);
    }
};

// For member initialiser lists: checks, then passes the parameters on.
inline const LeadLagPssParams& validated(const LeadLagPssParams& p) {
    p.validate();
    return p;
}

}  // namespace stabnet::control
