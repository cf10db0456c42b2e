// The one error of a run that is no fault of its stabilizer's damping: a
// service went away during it. Free of DDS, so that the orchestrator's
// phases can tell it apart without the transport's headers.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace stabnet::services {

// A service of the run went away during it (its DDS liveliness lease ran
// out): the plant, or the stabilizer of a run the plant then aborted. The
// run says nothing about the stabilizer's damping and may be run again on
// other services (the orchestrator's validation does).
class ServiceLost : public std::runtime_error {
public:
    ServiceLost(const std::string& what, std::string serviceId)
        : std::runtime_error(what), serviceId_(std::move(serviceId)) {}
    const std::string& serviceId() const { return serviceId_; }

private:
    std::string serviceId_;
};

}  // namespace stabnet::services
