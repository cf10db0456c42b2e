// What runs a stabnet service needs to know of it: the orchestrator starts
// services in threads (embedded mode), app/ starts one per process; both
// call serve() on a Service, whatever the service does.
#pragma once

#include <string>

namespace stabnet::services {

class Service {
public:
    virtual ~Service() = default;
    virtual const std::string& id() const = 0;
    // Serves runs until stopRequested() or, with once, after the first run
    // addressed to it (run or refused).
    virtual void serve(bool once) = 0;
};

}  // namespace stabnet::services
