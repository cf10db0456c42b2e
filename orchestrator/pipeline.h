// The experiment as a pipeline of phases, each written once and run on a
// Transport (in process or over DDS):
//
//   IdentificationPhase   the plant excited by the identification signal (per seed)
//   IdentifierPhase       the NARX identifier trained (LM) on that record and
//                         checked on the first validation scenario
//   ControllerPhase       the neural controller trained online, per variant
//   CpssTuningPhase       a cpss entry with a tune section: K, T1, T2
//                         optimised on the training scenarios (the tuned
//                         CPSS baseline, orchestrator/cpss_tuning.h)
//   ValidationPhase       every operating point x scenario x stabilizer
//                         (neural ones once per seed), a work queue over the
//                         transport's workers
//
// A phase whose marker file holds the same settings key as now (its inputs'
// keys included) and whose outputs are there is not run again: its outputs
// are read back (runOrReuse).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "config/experiment.h"
#include "orchestrator/cpss_tuning.h"
#include "orchestrator/orchestrator.h"
#include "orchestrator/run_attempts.h"
#include "orchestrator/report.h"
#include "orchestrator/transport.h"
#include "stabilizers/ann/narx_identifier.h"

namespace stabnet::orchestrator {

// What every phase works with.
struct PipelineContext {
    const config::Experiment& experiment;
    Transport& transport;
    std::filesystem::path runDir;
    ProgressSink progress;
    OrchestratorResult& result;

    void say(const std::string& phase, const std::string& detail, double fraction = -1.0) const {
        if (progress) progress(phase, detail, fraction);
    }
    // A recorded run's starts (validation.run_attempts), each start again told under `phase`.
    RunRetry runRetry(const std::string& phase, const std::string& runName) const {
        const int attempts = experiment.runAttempts;
        return {attempts, [this, phase, runName, attempts](const std::string& why, int next) {
                    say(phase, runName + ": " + why + "; run again (attempt " + std::to_string(next) + " of " +
                                   std::to_string(attempts) + ")");
                }};
    }
};

class Phase {
public:
    virtual ~Phase() = default;
    // "identification seed 1": how OrchestratorResult::phasesSkipped names it.
    virtual std::string label() const = 0;
    // The marker file; empty: the phase always runs.
    virtual std::string markerPath() const = 0;
    // Everything its outputs depend on (the settings key of the phase before
    // included), as one string.
    virtual std::string settingsKey() const = 0;
    virtual bool outputsPresent() const = 0;
    // Reads the outputs of an earlier run (a corrupt file fails here, naming it).
    virtual void reuse() = 0;
    virtual void run() = 0;
};

// Runs `phase`, or reuses its outputs when its marker says they are current.
void runOrReuse(Phase& phase, const PipelineContext& ctx);

// One key for a list of settings, as a marker file holds it.
std::string phaseKey(const std::vector<std::string>& parts);
// A number as it goes into a key: every digit that reads back the same double.
std::string exactText(double v);

class IdentificationPhase : public Phase {
public:
    IdentificationPhase(const PipelineContext& ctx, SeedArtifacts& seed);
    std::string label() const override;
    std::string markerPath() const override;
    std::string settingsKey() const override { return key_; }
    bool outputsPresent() const override;
    void reuse() override;
    void run() override;

private:
    const PipelineContext& ctx_;
    SeedArtifacts& art_;
    config::IdentificationSignal signal_;
    std::string key_;
};

class IdentifierPhase : public Phase {
public:
    IdentifierPhase(const PipelineContext& ctx, SeedArtifacts& seed, const std::string& identificationKey);
    std::string label() const override;
    std::string markerPath() const override;
    std::string settingsKey() const override { return key_; }
    bool outputsPresent() const override;
    void reuse() override;
    void run() override;
    const stabilizers::ann::NarxIdentifier& identifier() const { return identifier_; }

private:
    std::string modelPath() const;
    const PipelineContext& ctx_;
    SeedArtifacts& art_;
    std::string key_;
    stabilizers::ann::NarxIdentifier identifier_;
};

class ControllerPhase : public Phase {
public:
    ControllerPhase(const PipelineContext& ctx, SeedArtifacts& seed, const config::ControllerVariant& variant,
                    const IdentifierPhase& identifier);
    std::string label() const override;
    std::string markerPath() const override;
    std::string settingsKey() const override { return key_; }
    bool outputsPresent() const override;
    void reuse() override;
    void run() override;

private:
    const PipelineContext& ctx_;
    SeedArtifacts& art_;
    const config::ControllerVariant& variant_;
    const IdentifierPhase& identifier_;
    std::filesystem::path dir_;
    std::string key_;
    VariantArtifacts va_;
};

// Tunes one cpss entry with a tune section on the experiment's training
// scenarios at their own operating points; writes <entry name>.yaml (a
// stabilizer file, config/stabilizer_file.h) into the run directory. Its key:
// the training files' text, the start parameters and the tune settings.
class CpssTuningPhase : public Phase {
public:
    CpssTuningPhase(const PipelineContext& ctx, const config::StabilizerEntry& entry, const config::CpssTuning& tuning);
    std::string label() const override { return "cpss tuning " + entry_.name; }
    std::string markerPath() const override;
    std::string settingsKey() const override { return key_; }
    bool outputsPresent() const override;
    void reuse() override;
    void run() override;
    const control::LeadLagPssParams& tuned() const { return tuned_; }
    std::string filePath() const;

private:
    const PipelineContext& ctx_;
    const config::StabilizerEntry& entry_;
    const config::CpssTuning& tuning_;
    std::string key_;
    control::LeadLagPssParams tuned_;
};

class ValidationPhase : public Phase {
public:
    ValidationPhase(const PipelineContext& ctx, const std::vector<SeedArtifacts>& seeds) : ctx_(ctx), seeds_(seeds) {}
    std::string label() const override { return "validation"; }
    std::string markerPath() const override { return ""; }  // always run: the comparison is the point
    std::string settingsKey() const override { return ""; }
    bool outputsPresent() const override { return false; }
    void reuse() override {}
    void run() override;
    std::vector<RunRecord>& records() { return records_; }

private:
    const PipelineContext& ctx_;
    const std::vector<SeedArtifacts>& seeds_;
    std::vector<RunRecord> records_;
};

}  // namespace stabnet::orchestrator
