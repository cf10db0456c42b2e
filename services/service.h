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
    // Why serve() returned early, idle, so that its process makes the
    // service anew with a new DDS participant (a DDS Security handshake that
    // stalled for good: ServiceBase); "" when it did not.
    virtual std::string rejoinReason() const { return ""; }
};

}  // namespace stabnet::services
