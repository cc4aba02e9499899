// Growth layers (docs/model.md "Growth layers", eqs. 5–11): R(t, θ, y), the layer radius, and its
// inverse T.
//
// R(t, θ) = ∫₀ᵗ w(τ)(1 + ε(τ, θ)) dτ with the mean width w (trend and year-to-year variation)
// and the direction-dependent growth ε (1/k-spectrum harmonics, zero mean around the circle,
// plus the eccentric term e·cos(θ − θe)); taper subtracts τ·y. Because ε is a sum of angular
// harmonics with time-only coefficients, R is tabulated in t alone (C¹ cubic Hermite with exact
// derivatives) and evaluated at any θ from cos kθ, sin kθ.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/core/smooth.h"

namespace xylo {

class Rings {
public:
    static constexpr int kMaxHarmonics = 32;

    Rings(const RingsParams& params, uint64_t seed);

    /// The angular factors of one direction θ (radians), computed once per direction.
    struct Angle {
        double thetaRad = 0;
        double cosTheta = 1, sinTheta = 0;
        // Weights of the table columns: [0] multiplies R̄, [1 + 2k], [2 + 2k] the harmonics.
        double weight[1 + 2 * kMaxHarmonics];
        double weightDTheta[1 + 2 * kMaxHarmonics];  ///< ∂weight/∂θ
    };
    Angle angle(double thetaRad) const { return angle(thetaRad, std::cos(thetaRad), std::sin(thetaRad)); }
    /// The same with cos θ and sin θ already known.
    Angle angle(double thetaRad, double cosTheta, double sinTheta) const;

    /// R(t, θ) before taper, mm, and its partial derivatives.
    struct Layer {
        double radiusMm, dRdt, dRdTheta;
    };
    Layer layer(double tYears, const Angle& a) const {
        Cache c;
        return layer(tYears, a, c);
    }
    /// R(t, θ) only.
    double radius(double tYears, const Angle& a) const {
        Cache c;
        return radial(tYears, a, c).radiusMm;
    }

    /// The dot products of one direction's weights with two neighbouring table rows. Evaluations
    /// at nearby t in one direction share them; the cache only holds values that are a pure
    /// function of (direction, row), so results never depend on what was cached before.
    struct Cache {
        int n = -1, nTheta = -1;
        HermiteCubic r;       ///< R on row n's interval: from Σ w·value, Σ w·slope at rows n, n + 1
        HermiteCubic rTheta;  ///< ∂R/∂θ on row nTheta's: the same with ∂w/∂θ
    };
    /// R(t, θ) and ∂R/∂t (the local ring width w(t)(1 + ε(t, θ)), mm per year); dRdTheta unset.
    Layer radial(double tYears, const Angle& a, Cache& cache) const;
    /// R, ∂R/∂t and ∂R/∂θ.
    Layer layer(double tYears, const Angle& a, Cache& cache) const;
    /// The same in one pass without a cache (a direction used once). Gives the same numbers.
    Layer layerOnce(double tYears, const Angle& a) const;

    /// R and its first and second partial derivatives in (t, θ): the local metric of the end
    /// face around a point (used once per vessel).
    struct Jet {
        double r, rt, rth, rtt, rtth, rthth;
    };
    Jet jet(double tYears, double thetaRad) const;
    /// Bounds over the whole log: ∂R/∂t >= minRadiusDt(); |∂R/∂θ| <= angularSlopeBound()·R.
    double minRadiusDt() const { return mMinRadiusDt; }
    double angularSlopeBound() const { return mAngularSlopeBound; }

    /// T: the growth time whose layer passes through radius ρ (mm, before taper: ρ = r + τ·y)
    /// in direction a. Exact to |R(T) − ρ| < 1e-10·max(1, ρ) mm; a safeguarded Newton search
    /// from a tabulated start, so the result depends only on (ρ, θ).
    double growthTime(double rhoMm, const Angle& a, Cache& cache) const;
    double growthTime(double rhoMm, const Angle& a) const {
        Cache c;
        return growthTime(rhoMm, a, c);
    }

    /// R̄(t), the θ-mean layer radius (no taper), and its derivative w(t).
    double meanRadius(double tYears) const;
    double meanWidth(double tYears) const;
    /// Both at once (one table look-up), the same numbers as the two calls.
    struct Mean {
        double radiusMm, widthMm;
    };
    Mean meanRadiusAndWidth(double tYears) const;
    /// Inverse of R̄.
    double meanGrowthTime(double rhoMm) const;

    /// τ, radius lost per mm of height (taper_mm_per_m / 1000).
    double taper() const { return mTaper; }
    int years() const { return mYears; }
    /// The tables cover t in [0, tMax()] (a margin beyond the bark); beyond, R extends linearly.
    double tMax() const { return mTMax; }
    /// The bound b of |ε(t, θ)| (fluctuation + eccentricity), so (1 − b)R̄ <= R <= (1 + b)R̄.
    double angularBound() const { return mBound; }
    bool isCircular() const { return mColumns == 1 && mEccentricity == 0; }

    /// The year-knot mean width w_j at t = j + ½ (for tests and docs); with measured rings,
    /// ring j's width.
    double yearWidth(int j) const;
    /// Whether the widths are measured ones (RingsParams::widthsMm): then ring j, R̄(j + 1) −
    /// R̄(j), is exactly widthsMm[j].
    bool measured() const { return mSeries; }
    /// Where each ring's latewood starts, as a fraction of its year, for latewood fractions of
    /// its width (the earlywood's share of R̄ reached): 1 − fraction when w is constant in a year.
    std::vector<double> latewoodStarts(const std::vector<double>& latewoodFractions) const;

private:
    // The constructor's stages, in order.
    void yearWidths(const RingsParams& p, uint64_t seed);  ///< the mean width's year knots (measured: edges, bumps)
    void fluctuation(const RingsParams& p, uint64_t seed);  ///< harmonic scales c_k and knots u_k, v_k
    void integrate();      ///< the tables V, S: integrals of w·coef at the samples
    void packTables();     ///< bounds; the packed Hermite intervals, R̄'s cubics, |∂²R/∂t²|
    void inverseTables(double widthMm);  ///< R̄⁻¹ on a ρ grid; the (θ, ρ) start of the search for T
    double widthAt(double tYears) const;     ///< w(t), from the year knots (C¹ smoothstep)
    double seriesWidthIntegral(int i, double x) const;  ///< measured rings: ∫ w over [0, x] of row i's year
    double harmonicAt(int column, double tYears) const;  ///< the unscaled coefficient u_k or v_k at t
    int sampleIndex(double tYears, double& u) const {
        // t·(1/dt) rather than t/dt: dt is a power of two, so the product is the same number
        // and the search's dependency chain loses a division.
        const double x = tYears * mInvDt;
        int n = static_cast<int>(x);
        n = n < 0 ? 0 : (n > mSamples - 2 ? mSamples - 2 : n);
        u = x - n;
        return n;
    }
    void fillCache(int n, const Angle& a, Cache& c) const;
    void fillThetaCache(int n, const Angle& a, Cache& c) const;

    int mYears;
    double mTaper;
    double mEccentricity, mEccCos, mEccSin;
    double mBound;
    int mHarmonics;
    int mColumns;  ///< 1 + 2·harmonics (1 when there is no fluctuation)
    double mTMax;
    double mMinRadiusDt = 0, mAngularSlopeBound = 0;
    double mRadiusDt2Bound = 0;  ///< max |∂²R/∂t²| of the tabulated R over every direction
    double mDt;    ///< table spacing in years (a power of two)
    double mInvDt; ///< 1/mDt, exact
    int mSamples;
    // Row-major [sample][column]: integrals ∫ w·coef and their t-derivatives w·coef.
    std::vector<double> mValue, mSlope;
    std::vector<double> mPacked;  ///< [sample][column][V(n), S(n)·dt, V(n+1), S(n+1)·dt]
    std::vector<HermiteCubic> mMeanCubic;  ///< R̄ on each sample's interval (column 0)
    std::vector<double> mYearWidth;  ///< w_j for j = −1 .. years + margin
    double mFluctYears;
    bool mSeries = false;                ///< measured ring widths
    std::vector<double> mSeriesEdge;     ///< measured: w at t = j (index j + 1), the narrower ring's
    std::vector<double> mSeriesBump;     ///< measured: ring j's bump scale (index j + 1)
    std::vector<double> mHarmonicScale;  ///< c_k
    int64_t mKnotsPerColumn = 0;
    std::vector<double> mKnots;          ///< [column − 1][knot]: u_k, v_k at m·fluctuation_years
    // Inverse of R̄ on a uniform ρ grid (start of the search).
    double mDrho, mInvDrho;
    std::vector<double> mInverseMean;
    // Start of the search for T in the general case: t on a (θ, ρ) grid.
    int mInvThetaCount = 0;
    double mThetaToIndex = 0;
    std::vector<double> mInverse2d;
};

}  // namespace xylo
