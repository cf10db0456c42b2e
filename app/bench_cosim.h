#pragma once
#include <string>
namespace stabnet::app {
// stabnet bench cosim: lockstep throughput next to a raw UDP loopback floor,
// all measured in the same run, `repetitions` times in turn; medians and
// ranges are printed, with the targets (docs/PERFORMANCE.md).
int benchCosim(const std::string& stabnetExe, const std::string& scenarioFile, double tEndS, int roundTrips, int repetitions);
// The other end of its DDS ping-pong (`stabnet bench echo`, not listed in
// --help): answers roundTrips plant states, then returns.
int benchEcho(const std::string& partition, int roundTrips);
}
