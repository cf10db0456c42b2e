// Plant speed: the study's scenario (a) on the subtransient model, and the
// cost of one right-hand-side evaluation. Target: >= 1000x faster than real
// time on one core (docs/PERFORMANCE.md).
#include <benchmark/benchmark.h>

#include "config/scenario.h"

using namespace stabnet::plant;
using namespace stabnet::config;

namespace {
Scenario scenarioA() {
    Scenario s = loadScenario(STABNET_SOURCE_DIR "/scenarios/kharrazi2015_a.yaml");
    s.simulation.tEndS = 10.0;  // the 10 s of simulated time
    return s;
}
}  // namespace

static void ScenarioA_Genrou_10s(benchmark::State& state) {
    const Scenario s = scenarioA();
    long steps = 0;
    for (auto _ : state) {
        auto sim = buildSimulation(s);
        const RunSummary& r = sim->run(nullptr);
        if (r.outcome != Outcome::Completed) state.SkipWithError("scenario (a) did not complete");
        steps = r.solver.steps;
        benchmark::DoNotOptimize(r.final.dwPu);
    }
    state.counters["solver_steps"] = static_cast<double>(steps);
    // Simulated seconds per wall second: the real-time factor.
    state.counters["x_real_time"] = benchmark::Counter(10.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(ScenarioA_Genrou_10s)->Unit(benchmark::kMillisecond);

static void ScenarioA_Genrou_10s_Stepped10ms(benchmark::State& state) {
    // The co-simulation path: 1000 exchange steps with a changing held input.
    const Scenario s = [] {
        Scenario x = scenarioA();
        x.pss = NoPss{};
        return x;
    }();
    for (auto _ : state) {
        auto sim = buildSimulation(s);
        for (int k = 0; k < 1000; ++k) sim->advance(0.01, 1e-3 * std::sin(0.1 * k));
        benchmark::DoNotOptimize(sim->outputs().dwPu);
    }
    state.counters["x_real_time"] = benchmark::Counter(10.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(ScenarioA_Genrou_10s_Stepped10ms)->Unit(benchmark::kMillisecond);

static void RightHandSide_Genrou(benchmark::State& state) {
    auto plant = buildPlant(scenarioA());
    std::vector<double> x = plant->initialState(), dx(x.size());
    x[1] = 1e-3;  // off equilibrium so nothing is trivially zero
    for (auto _ : state) {
        plant->rhs(0.0, x.data(), dx.data());
        benchmark::DoNotOptimize(dx.data());
        benchmark::ClobberMemory();
    }
}
BENCHMARK(RightHandSide_Genrou);

BENCHMARK_MAIN();
