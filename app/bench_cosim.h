#pragma once
#include <string>
namespace stabnet::app {
// stabnet bench cosim: lockstep throughput next to a raw UDP loopback floor,
// all measured in the same run (docs/PERFORMANCE.md).
int benchCosim(const std::string& stabnetExe, const std::string& scenarioFile, double tEndS, int roundTrips);
}
