// The Lomb–Scargle periodogram (uneven samples), used to start a sinusoid's frequency near the
// global optimum: a least-squares fit started elsewhere falls into one of its many local minima.
#pragma once

#include <vector>

namespace xylo {

struct PeriodogramPeak {
    double frequency = 0;  ///< cycles per unit of x
    double power = 0;      ///< normalised power in [0, 1] (fraction of variance explained)
    bool atLowEdge = false;  ///< the best frequency is the lowest searched: the period may be longer
    /// The chance that noise alone (independent normal values) gives a peak this high anywhere
    /// in the band: 1 − (1 − (1 − power)^((N − 3)/2))^M, N the values searched (after binning),
    /// M = 2.5·span·(fMax − fMin) the effective number of independent frequencies of the
    /// oversampled search (2.5 × the Rayleigh count, calibrated by simulation of white noise on
    /// even and uneven sampling, 300 and 1000 points; the fit tests check it). Uneven weights
    /// and correlated noise make it approximate; it guards against a sinusoid fitted to noise.
    double falseAlarm = 1;
};

/// The frequency in [fMin, fMax] (cycles per unit x) whose sinusoid explains the most variance
/// of v(x) with weights w (empty: all 1), on a grid `oversample` times finer than 1/(x range).
/// Above 1024 points the data are first averaged into 1024 bins of x, which places any peak of
/// period above 1/512 of the record (the fit then uses every point).
PeriodogramPeak lombScargle(const std::vector<double>& x, const std::vector<double>& v, const std::vector<double>& w,
                            double fMin, double fMax, int oversample = 8);

}  // namespace xylo
