// Runs a SmibPlant through time: scheduled events, roots (limiters,
// saturation breakpoints, pole slip), and two ways to drive it:
//   - run(): the whole scenario with the plant's embedded components,
//     recording at a fixed output step;
//   - advance(): one co-simulation exchange step with the external
//     stabilizer signal held constant over it (zero-order hold).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "plant/events.h"
#include "plant/smib.h"
#include "plant/solver/cvode_integrator.h"

namespace stabnet::plant {

enum class Outcome { Running, Completed, PoleSlip, Aborted };
std::string toString(Outcome o);

struct SimulationSettings {
    double tEndS = 10.0;
    double outputStepS = 0.01;
    solver::Tolerances tolerances;
    double poleSlipAngleDeg = 180.0;
};

struct RunSummary {
    Outcome outcome = Outcome::Running;
    std::string reason;       // why it stopped, for PoleSlip and Aborted
    double tStopS = 0.0;
    double peakAbsDwPu = 0.0;
    double tPeakS = 0.0;
    PlantOutputs final;
    solver::CvodeIntegrator::Statistics solver;  // filled when the run stops
    long modeSwitches = 0;    // limiter mode changes (a chattering limiter shows here)
    long rootStops = 0;
    std::vector<std::string> eventLog;
};

class Simulation {
public:
    Simulation(std::unique_ptr<SmibPlant> plant, std::vector<Event> events, SimulationSettings settings);

    double time() const { return integrator_->time(); }
    PlantOutputs outputs() const;
    Outcome outcome() const { return summary_.outcome; }
    const RunSummary& summary() const { return summary_; }
    const SmibPlant& plant() const { return *plant_; }
    SmibPlant& plant() { return *plant_; }
    const SimulationSettings& settings() const { return settings_; }

    // Whole run to settings.tEndS; sink gets t = 0 and every output step.
    const RunSummary& run(const std::function<void(const PlantOutputs&)>& sink);

    // One exchange step: advance from time() to time() + dtS with the
    // external stabilizer signal held at upssPu. Returns the outcome so far.
    Outcome advance(double dtS, double upssPu);
    // The same, to an absolute time (lockstep step k ends at (k+1) h exactly).
    Outcome advanceTo(double tTargetS, double upssPu);

private:
    // Integrate to tTarget without stepping past tTarget or the next event.
    // interpolate: the integrator may step beyond tTarget (run()); otherwise
    // it stops on it exactly (advance(), where the input changes there).
    void integrateTo(double tTarget, bool interpolate);
    void applyDueEvents();
    void handleRoots();
    void track(const PlantOutputs& o);
    void stop(Outcome o, const std::string& reason);

    std::unique_ptr<SmibPlant> plant_;
    std::vector<Event> events_;  // sorted by time
    std::size_t nextEvent_ = 0;
    SimulationSettings settings_;
    std::unique_ptr<solver::CvodeIntegrator> integrator_;
    RunSummary summary_;
    double tLastRoot_ = -1.0;
    int rootsAtSameTime_ = 0;
};

}  // namespace stabnet::plant
