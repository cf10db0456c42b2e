// Parameters of the conventional lead-lag PSS (CPSS), shared by the
// continuous form embedded in the plant's ODE and the sampled stabilizer:
//
//   UPSS = clamp( K * sTw/(1+sTw) * (1+sT1)/(1+sT2) * (1+sT3)/(1+sT4) * dw , VSmin, VSmax )
//
// Input: rotor speed deviation dw, pu. A stage with T1 = T2 = 0 is unity.
#pragma once

#include "plant/param_error.h"

namespace stabnet::stabilizers {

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
        using plant::ParamError;
        plant::requireNonNegative("K", gain);
        plant::requirePositive("Tw", tWashoutS);
        plant::requireNonNegative("T1", t1S);
        plant::requireNonNegative("T2", t2S);
        plant::requireNonNegative("T3", t3S);
        plant::requireNonNegative("T4", t4S);
        if (t2S == 0.0 && t1S != 0.0) throw ParamError("T2", "must be > 0 when T1 is given");
        if (t4S == 0.0 && t3S != 0.0) throw ParamError("T4", "must be > 0 when T3 is given");
        plant::requireLess("VSmin", vsMinPu, "VSmax", vsMaxPu);
    }
};

// For member initialiser lists: checks, then passes the parameters on.
inline const LeadLagPssParams& validated(const LeadLagPssParams& p) {
    p.validate();
    return p;
}

}  // namespace stabnet::stabilizers
