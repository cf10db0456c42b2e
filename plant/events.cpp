#include "plant/events.h"

namespace stabnet::plant {

std::string Event::describe() const {
    const std::string at = "t=" + fmtValue(tS) + " s: ";
    switch (type) {
        case Type::Fault:
            return at + "three-phase fault at " + fault.location.describe() +
                   (std::abs(fault.impedance) == 0.0 ? " (bolted)"
                                                     : " (Zf = " + fmtValue(fault.impedance.real()) + " + j" +
                                                           fmtValue(fault.impedance.imag()) + " pu)");
        case Type::ClearFault: return at + "fault cleared" + (tripFaultedCircuit ? ", faulted circuit tripped" : "");
        case Type::TripCircuit: return at + "circuit " + std::to_string(circuit + 1) + " tripped";
        case Type::RecloseCircuit: return at + "circuit " + std::to_string(circuit + 1) + " reclosed";
        case Type::LoadStep:
            return at + "local load step dP = " + fmtValue(dpPercent) + " %, dQ = " + fmtValue(dqPercent) + " %";
        case Type::MechanicalPowerStep: return at + "mechanical power reference step " + fmtValue(deltaPu) + " pu";
        case Type::VoltageReferenceStep: return at + "voltage reference step " + fmtValue(deltaPu) + " pu";
    }
    return at + "?";
}

}  // namespace stabnet::plant
