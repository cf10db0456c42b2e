// Scheduled disturbances. Each is applied where the integrator has stopped
// exactly on its time; the integrator is then re-initialised.
#pragma once

#include <string>

#include "plant/network/network.h"

namespace stabnet::plant {

struct Event {
    enum class Type {
        Fault,                  // apply a three-phase fault
        ClearFault,             // remove the fault; optionally trip the faulted circuit
        TripCircuit,            // open a circuit
        RecloseCircuit,         // close a circuit
        LoadStep,               // change the local load by a percentage of its initial P and Q
        MechanicalPowerStep,    // step Pm (constant power) or the governor's reference
        VoltageReferenceStep,   // step the AVR reference
    };

    double tS = 0.0;
    Type type = Type::Fault;
    Fault fault;                 // Fault
    bool tripFaultedCircuit = false;  // ClearFault
    int circuit = -1;            // TripCircuit, RecloseCircuit (0-based)
    double dpPercent = 0.0;      // LoadStep
    double dqPercent = 0.0;      // LoadStep
    double deltaPu = 0.0;        // MechanicalPowerStep, VoltageReferenceStep

    std::string describe() const;
};

}  // namespace stabnet::plant
