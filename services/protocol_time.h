// The protocol's time (docs/PROTOCOL.md): a state's time_s is its step's,
// t = k h, and an answer echoes its state's. Checked by the plant's gate,
// the stabilizer service and the C API, with one tolerance: far below any
// exchange step, far above the rounding of k h computed another way. A
// sample that breaks it may have another layout under the same type name
// (Fast DDS 2.9 matches topics by type name alone). Header only, no
// dependencies: the C API uses it too.
#pragma once

#include <cmath>
#include <cstdint>

namespace stabnet::services {

constexpr double kTimeToleranceS = 1e-6;

// Two times of the protocol are the same (false if either is NaN).
inline bool sameProtocolTime(double a, double b) { return std::abs(a - b) <= kTimeToleranceS; }

// A state's time is its step's. The final state is exempt where this is
// used: it may carry the time the plant stopped inside a step (a pole slip).
inline bool stateTimeConsistent(std::uint64_t step, double timeS, double exchangeStepS) {
    return sameProtocolTime(timeS, static_cast<double>(step) * exchangeStepS);
}

}  // namespace stabnet::services
