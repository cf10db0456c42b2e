// Identification signals applied in place of UPSS while the neural
// identifier's record is taken.
//
// Multisine, after the reference toolbox's idinput(N, 'sine', band, levels,
// [sinusoids trials gridSkip]): frequencies on the grid 2 pi j / N (one
// period per record, j = 1, 1+skip, ...) inside band (a fraction of the
// Nyquist frequency), spread evenly over it; the phases of each trial are
// drawn from the seed and the trial with the lowest peak is kept (a low
// crest factor puts more energy into the plant within the PSS limits);
// then scaled so its range is exactly levels.
//
// PRBS: a maximum-length shift-register sequence held for a clock period of
// round(1 / band_high) samples, mapped onto levels.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace stabnet::stabilizers::ann {

struct MultisineSpec {
    double bandLow = 0.002;    // fraction of Nyquist: 0.1 Hz at h = 10 ms
    double bandHigh = 0.06;    // 3 Hz at h = 10 ms
    double levelMinPu = -0.05;
    double levelMaxPu = 0.05;
    int sinusoids = 30;
    int trials = 10;
    int gridSkip = 1;
    std::uint64_t seed = 1;
};

struct PrbsSpec {
    double bandHigh = 0.06;  // the clock period is round(1 / bandHigh) samples
    double levelMinPu = -0.05;
    double levelMaxPu = 0.05;
    int registerLength = 0;  // 0: the shortest whose period covers the record (max 20)
};

struct Excitation {
    std::vector<double> values;       // one per sample
    std::vector<double> frequenciesHz;  // multisine lines (empty for PRBS)
};

// An identification signal as an experiment or a scenario names it
// (cosim.stabilizer.excitation): the band in Hz, turned into fractions of
// Nyquist for the run's sample time by makeExcitation.
struct ExcitationSignal {
    enum class Kind { Multisine, Prbs } kind = Kind::Multisine;
    MultisineSpec multisine;
    PrbsSpec prbs;
    double bandLowHz = 0.1;
    double bandHighHz = 3.0;
};

// The signal's N samples at sample time h: the same values on every host
// (the multisine's phases come from its seed).
Excitation makeExcitation(const ExcitationSignal& signal, std::size_t samples, double sampleTimeS);

// N samples at sample time h; throws std::invalid_argument naming the bad field.
Excitation multisine(std::size_t samples, double sampleTimeS, const MultisineSpec& spec);
Excitation prbs(std::size_t samples, const PrbsSpec& spec);

}  // namespace stabnet::stabilizers::ann
