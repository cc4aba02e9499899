// The fibre gradient G (docs/model.md "Grain", eqs. 12–16; paper §4.1–4.2, eq. 1) and the phase
// table Φ(t, y) = ∫₀ʸ G(t, y') dy' (docs/model.md eq. 17; paper §4.3) with its exact partial
// derivatives.
//
// G(t, y) = g1 + g1'·t  +  A sin(2πy/L + φw)  +  B sin(2πt/P + φi)  +  Δg(t, y)
// The spiral, wavy and interlocked terms integrate analytically; Δg is bounded fractal value
// noise (smoothstep-interpolated hashed knots, octaves halving in size and amplitude) whose
// y-integral is exact from per-row prefix sums, so Φ is C¹ and its derivatives are analytic.
#pragma once

#include <cstdint>
#include <vector>

#include "xylo/config/config.h"

namespace xylo {

class Grain {
public:
    /// @param meanWidthMm converts the noise's scale along y (mm) to one in growth time (years)
    /// @param tMaxYears, lengthMm the extent the noise tables cover (t and y are clamped to them)
    Grain(const GrainParams& params, double meanWidthMm, double tMaxYears, double lengthMm, uint64_t seed);

    /// Knots the noise tables of these parameters hold; throws InputError beyond what a
    /// machine can sensibly hold (the check the constructor makes, without allocating).
    static size_t noiseKnots(const GrainParams& params, double meanWidthMm, double tMaxYears, double lengthMm);

    struct Phase {
        double phiMm;   ///< Φ(t, y): tangential travel of the fibre from the y = 0 face, mm
        double dPhiDt;  ///< ∂Φ/∂t, mm per year
        double dPhiDy;  ///< ∂Φ/∂y = G(t, y), dimensionless
    };
    Phase phase(double tYears, double yMm) const { return phase(tYears, yMm, axial(yMm)); }

    static constexpr int kMaxOctaves = 8;  ///< grain.noise.octaves' upper limit
    /// What phase() computes from y alone: the wavy term and where y falls in each noise
    /// octave's columns. Points at one height (a lattice's voxels share a few) can share it.
    struct Axial {
        double wavyPhiMm = 0, wavyDPhiDy = 0;
        int col[kMaxOctaves];
        double uy[kMaxOctaves], sy[kMaxOctaves], iy[kMaxOctaves];  ///< u, s(u), ∫s in the column
    };
    Axial axial(double yMm) const;
    /// phase() with axial(yMm) already known: the same numbers.
    Phase phase(double tYears, double yMm, const Axial& axial) const;

    /// G(t, y) alone.
    double slope(double tYears, double yMm) const { return phase(tYears, yMm).dPhiDy; }

    /// The fractal term Δg(t, y) alone (for tests: |Δg| <= noise.max).
    double noise(double tYears, double yMm) const;

    bool isStraight() const { return mStraight; }

private:
    struct Octave {
        double dt, dy, amplitude, invDt, invDy;
        int rows, cols;             ///< knots in t and in y
        std::vector<double> value;  ///< [row][col] knot values in [−1, 1]
        std::vector<double> prefix; ///< [row][col] ∫₀^{y_col} of the row's interpolant
    };
    struct NoiseEval {
        double value, integral, integralDt;
    };
    NoiseEval evalNoise(double t, double y, const Axial& axial) const;

    GrainParams mP;
    double mLengthMm, mTMax;
    bool mStraight;
    double mWavyK = 0, mWavyAOverK = 0, mWavyCos0 = 1, mInterK = 0;
    std::vector<Octave> mOctaves;
};

}  // namespace xylo
