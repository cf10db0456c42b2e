// Neural PSS benchmarks: identifier training with Levenberg-Marquardt on the
// SMIB identification record (20,000 samples, n = 2, 10 hidden, to its
// stopping rule), and one online update of the neural controller.
#include <benchmark/benchmark.h>

#include <cmath>

#include "common/heap_tuning.h"
#include "orchestrator/direct_transport.h"
#include "orchestrator/phases.h"
#include "stabilizers/ann/excitation.h"
#include "stabilizers/ann/identifier_training.h"
#include "stabilizers/ann/neural_controller.h"

using namespace stabnet;
using namespace stabnet::stabilizers::ann;

namespace {

const Dataset& smibRecord() {
    static const Dataset d = [] {
        const config::Scenario sc = config::loadScenario(STABNET_SOURCE_DIR "/scenarios/kharrazi2015_identification.yaml");
        orchestrator::DirectTransport inProcess;
        return orchestrator::runIdentification(inProcess, sc, orchestrator::IdentificationSignal{}, "bench");
    }();
    return d;
}

void BM_IdentifierLm20k(benchmark::State& state) {
    const Dataset& d = smibRecord();
    IdentifierTrainingSettings s;  // n = 2, 10 hidden, trainlm defaults, seed 1
    IdentifierTrainingReport rep;
    for (auto _ : state) {
        auto id = trainIdentifier(d, s, rep);
        benchmark::DoNotOptimize(id.network().weights().data());
    }
    state.counters["samples"] = static_cast<double>(d.size());
    state.counters["epochs"] = rep.lm.epochs;
    state.counters["ms_per_epoch"] = 1e3 * rep.wallS / std::max(1, rep.lm.epochs);
    state.SetLabel(rep.lm.stopReason);
}
BENCHMARK(BM_IdentifierLm20k)->Unit(benchmark::kMillisecond)->Iterations(3);

// A known nonlinear NARX system driven by a multisine, 20,000 samples: a
// record on which LM runs many epochs before its validation stop.
const Dataset& knownNarxRecord() {
    static const Dataset d = [] {
        MultisineSpec spec;
        spec.bandLow = 0.01;
        spec.bandHigh = 0.5;
        spec.sinusoids = 40;
        spec.levelMinPu = -1.5;
        spec.levelMaxPu = 1.5;
        const std::size_t n = 20000;
        const auto u = multisine(n, 1.0, spec).values;
        Dataset r;
        r.sampleTimeS = 1.0;
        r.upssPu = u;
        r.omegaPu.assign(n, 0.0);
        for (std::size_t k = 0; k < n; ++k) r.timeS.push_back(static_cast<double>(k));
        for (std::size_t k = 1; k + 1 < n; ++k)
            r.omegaPu[k + 1] = 0.6 * r.omegaPu[k] - 0.2 * r.omegaPu[k - 1] + 0.5 * std::tanh(u[k]) + 0.1 * u[k - 1] * r.omegaPu[k];
        return r;
    }();
    return d;
}

void BM_IdentifierLm20kKnownNarx(benchmark::State& state) {
    const Dataset& d = knownNarxRecord();
    IdentifierTrainingSettings s;
    IdentifierTrainingReport rep;
    for (auto _ : state) {
        auto id = trainIdentifier(d, s, rep);
        benchmark::DoNotOptimize(id.network().weights().data());
    }
    state.counters["epochs"] = rep.lm.epochs;
    state.counters["ms_per_epoch"] = 1e3 * rep.wallS / std::max(1, rep.lm.epochs);
    state.counters["test_nrmse"] = rep.oneStepTest.nrmse;
    state.SetLabel(rep.lm.stopReason);
}
BENCHMARK(BM_IdentifierLm20kKnownNarx)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_ControllerUpdate(benchmark::State& state) {
    NarxIdentifier id({2, 10}, 0.01, MinMax{0.99, 1.01}, MinMax{-0.1, 0.1});
    id.network().initialise(1);
    NeuralController nc({2, 2, 10}, 0.01, 0.01, -0.1, 0.1);
    nc.network().initialise(2);
    ControllerTrainingSettings s;
    s.horizon = static_cast<int>(state.range(0));
    s.learningRate = 1e-6;  // the weights barely move: every iteration does the same work
    ControllerTrainer trainer(id, nc, s);
    SignalHistory h(trainer.historyLength());
    h.reset(1.002, 0.01);
    for (auto _ : state) benchmark::DoNotOptimize(trainer.step(h));
    state.SetLabel("horizon " + std::to_string(s.horizon));
}
BENCHMARK(BM_ControllerUpdate)->Arg(1)->Arg(10)->Arg(30)->Unit(benchmark::kMicrosecond);

void BM_ControllerForward(benchmark::State& state) {
    NeuralController nc({2, 2, 10}, 0.01, 0.01, -0.1, 0.1);
    nc.network().initialise(2);
    const double dw[3] = {0.001, 0.002, 0.0015}, u[2] = {0.01, 0.0};
    for (auto _ : state) benchmark::DoNotOptimize(nc.output(dw, u));
}
BENCHMARK(BM_ControllerForward)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
    stabnet::common::keepFreedHeapForReuse();  // as the command line does
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
