#include "orchestrator/phases.h"

#include <cmath>
#include <stdexcept>

#include "services/lockstep.h"
#include "stabilizers/ann/ann_stabilizer.h"
#include "stabilizers/registry.h"

namespace stabnet::orchestrator {

namespace ann = stabilizers::ann;

namespace {

// Plays a precomputed signal as the stabilizer output, added to a base
// stabilizer's output when there is one.
class SignalPlayer : public stabilizers::Stabilizer {
public:
    SignalPlayer(std::vector<double> values, std::unique_ptr<stabilizers::Stabilizer> base)
        : values_(std::move(values)), base_(std::move(base)) {}
    std::string kind() const override { return "excitation"; }
    void reset() override {
        if (base_) base_->reset();
    }
    double step(const stabilizers::StabilizerInput& in) override {
        const double u = in.step < values_.size() ? values_[in.step] : 0.0;
        return base_ ? u + base_->step(in) : u;
    }

private:
    std::vector<double> values_;
    std::unique_ptr<stabilizers::Stabilizer> base_;
};

}  // namespace

ann::Dataset recordRun(const plant::Scenario& scenario, stabilizers::Stabilizer& stabilizer, plant::RunSummary* summary) {
    ann::Dataset d;
    d.sampleTimeS = scenario.cosim.exchangeStepS;
    std::vector<double> outputs;
    // Wraps the stabilizer to see what it answers at each step.
    class Recorder : public stabilizers::Stabilizer {
    public:
        Recorder(stabilizers::Stabilizer& inner, std::vector<double>& out) : inner_(inner), out_(out) {}
        std::string kind() const override { return inner_.kind(); }
        void reset() override { inner_.reset(); }
        double step(const stabilizers::StabilizerInput& in) override {
            const double u = inner_.step(in);
            out_.push_back(u);
            return u;
        }

    private:
        stabilizers::Stabilizer& inner_;
        std::vector<double>& out_;
    } recorder(stabilizer, outputs);
    const auto r = services::runDirect(scenario, recorder, [&](const services::StepState& s) {
        if (s.finalStep) return;
        d.timeS.push_back(s.outputs.tS);
        d.omegaPu.push_back(s.outputs.omegaPu);
    });
    const std::size_t delay = scenario.cosim.computationDelaySteps;
    d.upssPu.assign(d.timeS.size(), 0.0);
    for (std::size_t k = delay; k < d.timeS.size() && k - delay < outputs.size(); ++k) d.upssPu[k] = outputs[k - delay];
    if (summary) *summary = r.summary;
    if (r.summary.outcome == plant::Outcome::Aborted)
        throw std::runtime_error(scenario.sourceFile + ": the recorded run aborted: " + r.summary.reason);
    return d;
}

ann::Dataset runIdentification(const plant::Scenario& scenario, const IdentificationSignal& signal,
                               std::vector<double>* linesHz, plant::RunSummary* summary) {
    if (scenario.hasEmbeddedPss())
        throw std::invalid_argument(scenario.sourceFile + ": pss: the identification run needs pss.model: none "
                                    "(the excitation signal takes the PSS's place)");
    const double h = scenario.cosim.exchangeStepS;
    const double nyquistHz = 0.5 / h;
    const auto samples = static_cast<std::size_t>(std::llround(scenario.simulation.tEndS / h)) + 1;
    ann::Excitation e;
    if (signal.kind == IdentificationSignal::Kind::Multisine) {
        ann::MultisineSpec spec = signal.multisine;
        spec.bandLow = signal.bandLowHz / nyquistHz;
        spec.bandHigh = signal.bandHighHz / nyquistHz;
        e = ann::multisine(samples, h, spec);
    } else {
        ann::PrbsSpec spec = signal.prbs;
        spec.bandHigh = std::min(1.0, signal.bandHighHz / nyquistHz);
        e = ann::prbs(samples, spec);
    }
    if (linesHz) *linesHz = e.frequenciesHz;
    std::unique_ptr<stabilizers::Stabilizer> base;
    if (scenario.cosim.stabilizer.kind != "none")
        base = stabilizers::makeStabilizer(scenario.cosim.stabilizer, scenario.cosim.exchangeStepS);
    SignalPlayer player(e.values, std::move(base));
    return recordRun(scenario, player, summary);
}

ann::NeuralController trainController(const ann::NarxIdentifier& identifier, const ControllerTrainingPlan& plan,
                                      std::vector<EpisodeResult>& episodes, std::vector<TrainingLogRow>* log,
                                      const std::function<void(const EpisodeResult&)>& onEpisode) {
    if (plan.disturbances.empty()) throw std::invalid_argument("controller training: no training disturbances");
    if (plan.episodes < 1) throw std::invalid_argument("controller training: episodes must be >= 1");
    ann::NeuralController nc(plan.structure, identifier.sampleTimeS(), plan.dwScalePu, plan.upssMinPu, plan.upssMaxPu);
    nc.network().initialise(plan.seed);
    ann::AssuranceSettings training;  // the NC learns unsupervised and unlimited: its gradient must see what it applies
    training.supervisorEnabled = false;
    training.rateLimitPuPerS = 0.0;
    for (int ep = 1; ep <= plan.episodes; ++ep) {
        for (const auto& sc : plan.disturbances) {
            if (std::abs(sc.cosim.exchangeStepS - identifier.sampleTimeS()) > 1e-12)
                throw std::invalid_argument(sc.sourceFile + ": cosim.exchange_step (" + std::to_string(sc.cosim.exchangeStepS) +
                                            " s) differs from the identifier's sample time (" +
                                            std::to_string(identifier.sampleTimeS()) + " s)");
            if (sc.hasEmbeddedPss()) throw std::invalid_argument(sc.sourceFile + ": pss: training needs pss.model: none");
            ann::AnnStabilizer learner({identifier, nc}, nullptr, training, sc.cosim.exchangeStepS, plan.training);
            EpisodeResult r;
            r.episode = ep;
            r.scenario = sc.name;
            const double h = sc.cosim.exchangeStepS;
            const auto run = services::runDirect(sc, learner, [&](const services::StepState& s) {
                if (s.finalStep) return;
                r.itae += s.outputs.tS * std::abs(s.outputs.dwPu) * h;
            });
            const auto& logSteps = learner.trainingLog();
            for (const auto& s : logSteps) r.meanCost += s.cost;
            r.steps = logSteps.size();
            if (r.steps) r.meanCost /= static_cast<double>(r.steps);
            r.outcome = plant::toString(run.summary.outcome);
            r.peakAbsDwPu = run.summary.peakAbsDwPu;
            if (log)
                for (std::size_t k = 0; k < logSteps.size(); ++k)
                    log->push_back({ep, static_cast<double>(k) * h, logSteps[k]});
            nc = learner.controller();  // the weights it learnt carry into the next episode
            episodes.push_back(r);
            if (onEpisode) onEpisode(r);
        }
    }
    return nc;
}

}  // namespace stabnet::orchestrator
