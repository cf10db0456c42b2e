#include "plant/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stabnet::plant {

namespace {
constexpr double kTimeEps = 1e-12;
constexpr int kMaxRootsAtOneTime = 50;
}  // namespace

std::string toString(Outcome o) {
    switch (o) {
        case Outcome::Running: return "running";
        case Outcome::Completed: return "stable";
        case Outcome::PoleSlip: return "pole_slip";
        case Outcome::Aborted: return "aborted";
    }
    return "?";
}

Simulation::Simulation(std::unique_ptr<SmibPlant> plant, std::vector<Event> events, SimulationSettings settings)
    : plant_(std::move(plant)), events_(std::move(events)), settings_(settings) {
    std::stable_sort(events_.begin(), events_.end(), [](const Event& a, const Event& b) { return a.tS < b.tS; });
    integrator_ = std::make_unique<solver::CvodeIntegrator>(*plant_, 0.0, plant_->initialState(), settings_.tolerances);
    applyDueEvents();  // events at t = 0
    track(outputs());
}

PlantOutputs Simulation::outputs() const { return plant_->outputs(time(), integrator_->state().data()); }

void Simulation::stop(Outcome o, const std::string& reason) {
    summary_.outcome = o;
    summary_.reason = reason;
    summary_.tStopS = time();
    summary_.solver = integrator_->statistics();
}

void Simulation::track(const PlantOutputs& o) {
    if (std::abs(o.dwPu) > summary_.peakAbsDwPu) {
        summary_.peakAbsDwPu = std::abs(o.dwPu);
        summary_.tPeakS = o.tS;
    }
    summary_.final = o;
}

void Simulation::applyDueEvents() {
    bool any = false;
    while (nextEvent_ < events_.size() && events_[nextEvent_].tS <= time() + kTimeEps) {
        const Event& e = events_[nextEvent_++];
        try {
            plant_->applyEvent(e);
        } catch (const std::exception& ex) {
            stop(Outcome::Aborted, e.describe() + ": " + ex.what());
            return;
        }
        summary_.eventLog.push_back(e.describe());
        any = true;
    }
    if (any) {
        std::vector<double> x = integrator_->state();
        summary_.modeSwitches += plant_->updateModes(time(), x) ? 1 : 0;
        integrator_->reinit(time(), x);
    }
}

void Simulation::handleRoots() {
    const std::vector<int> found = integrator_->rootsFound();
    const std::size_t slip = plant_->poleSlipRoot();
    if (found[slip] != 0 || found[slip + 1] != 0) {
        stop(Outcome::PoleSlip, "loss of synchronism: rotor angle passed +/-" +
                                    fmtValue(settings_.poleSlipAngleDeg) + " deg at t=" + fmtValue(time()) + " s");
        return;
    }
    ++summary_.rootStops;
    if (std::abs(time() - tLastRoot_) < 1e-9) {
        if (++rootsAtSameTime_ > kMaxRootsAtOneTime) {
            stop(Outcome::Aborted, "limiter chatter: more than " + std::to_string(kMaxRootsAtOneTime) +
                                       " root stops at t=" + fmtValue(time()) + " s");
            return;
        }
    } else {
        rootsAtSameTime_ = 0;
        tLastRoot_ = time();
    }
    std::vector<double> x = integrator_->state();
    if (plant_->updateModes(time(), x)) ++summary_.modeSwitches;
    integrator_->reinit(time(), x);
}

void Simulation::integrateTo(double tTarget, bool interpolate) {
    while (summary_.outcome == Outcome::Running && time() < tTarget - kTimeEps) {
        const double tEvent =
            nextEvent_ < events_.size() ? events_[nextEvent_].tS : std::numeric_limits<double>::infinity();
        const double tOut = std::min(tTarget, tEvent);
        const double tStop = interpolate ? std::min(tEvent, settings_.tEndS) : tOut;
        solver::CvodeIntegrator::Stop s;
        try {
            s = integrator_->advance(tOut, std::max(tStop, tOut));
        } catch (const solver::SolverError& ex) {
            stop(Outcome::Aborted, std::string("integration failed: ") + ex.what());
            return;
        }
        if (s == solver::CvodeIntegrator::Stop::Root) {
            handleRoots();
            continue;
        }
        if (std::abs(time() - tEvent) <= kTimeEps) applyDueEvents();
    }
}

const RunSummary& Simulation::run(const std::function<void(const PlantOutputs&)>& sink) {
    if (sink) sink(outputs());
    const long nSteps = std::lround(settings_.tEndS / settings_.outputStepS);
    for (long k = 1; k <= nSteps && summary_.outcome == Outcome::Running; ++k) {
        integrateTo(std::min(static_cast<double>(k) * settings_.outputStepS, settings_.tEndS), true);
        const PlantOutputs o = outputs();
        track(o);
        if (sink) sink(o);
    }
    if (summary_.outcome == Outcome::Running) stop(Outcome::Completed, "");
    return summary_;
}

Outcome Simulation::advance(double dtS, double upssPu) { return advanceTo(time() + dtS, upssPu); }

Outcome Simulation::advanceTo(double tTargetS, double upssPu) {
    if (summary_.outcome != Outcome::Running) return summary_.outcome;
    if (upssPu != plant_->externalUpss()) {
        plant_->setExternalUpss(upssPu);  // throws on NaN/Inf before anything is integrated
        // A step in the input is a discontinuity for the BDF history, not
        // for df/dx: the last Jacobian may be kept (CvodeIntegrator::Restart).
        integrator_->reinit(time(), integrator_->state(), solver::CvodeIntegrator::Restart::InputStep);
    }
    // Exchange steps are added up in floating point: a target within 1e-9 s
    // of the end is the end.
    double target = tTargetS;
    if (std::abs(target - settings_.tEndS) < 1e-9) target = settings_.tEndS;
    integrateTo(target, false);
    track(outputs());
    if (summary_.outcome == Outcome::Running && time() >= settings_.tEndS - 1e-9) stop(Outcome::Completed, "");
    return summary_.outcome;
}

}  // namespace stabnet::plant
