// Growth layers: the tabulated R(t, θ) and the monotone search for T.
#include "xylo/model/rings.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "xylo/core/error.h"
#include "xylo/core/hash.h"
#include "xylo/core/smooth.h"
#include "xylo/core/vec.h"

namespace xylo {

namespace {
constexpr double kSamplesPerYear = 32.0;  // a power of two: t·32 is exactly t/dt (sampleIndex)
constexpr double kMarginYears = 2.0;
// Gauss–Legendre, 4 points on [−1, 1].
constexpr double kGaussX[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
constexpr double kGaussW[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};

/// The root of an increasing f in [lo, hi] (hi may be +inf) from `t`: Newton's step where it stays
/// inside the bracket and at least halves the step before last, else bisection (hi = inf: t → 2t + 1),
/// the bracket shrinking with every evaluation (rtsafe's safeguard). Plain Newton — and Newton that
/// only stays inside the bracket — oscillates where the slope changes 50-fold within a year (next
/// to a narrow or missing ring) and stops in another ring. Stops at |f| <= tol, or without the
/// evaluation when a Newton step's residual is known to be within tol/4: |f(next)| <= ½·f''max·step²
/// (Taylor; f''max +inf: never). `eval(t)` gives {f(t), f'(t)}, f' > 0.
template <class Eval>
double solveIncreasing(Eval&& eval, double t, double lo, double hi, double tol, double curvatureBound) {
    double stepBeforeLast = std::numeric_limits<double>::infinity(), lastStep = stepBeforeLast;
    for (int iter = 0; iter < 200; ++iter) {
        const auto [f, slope] = eval(t);
        if (std::fabs(f) <= tol) break;
        if (f < 0) lo = t; else hi = t;
        if (hi - lo < 1e-15 * std::max(1.0, t)) break;
        const double newtonStep = f / slope;
        double next = t - newtonStep;
        const bool newton = next > lo && next < hi && 2 * std::fabs(newtonStep) <= std::fabs(stepBeforeLast);
        if (!newton) next = std::isfinite(hi) ? 0.5 * (lo + hi) : 2 * t + 1;
        const double step = std::fabs(next - t);
        stepBeforeLast = lastStep;
        lastStep = step;
        t = next;
        if (newton && (0.5 * curvatureBound * step * step <= 0.25 * tol || step < 1e-13 * std::max(1.0, t))) break;
    }
    return t;
}
}  // namespace

Rings::Rings(const RingsParams& p, uint64_t seed)
    : mYears(p.years),
      mTaper(p.taperMmPerM / 1000.0),
      mEccentricity(p.eccentricity),
      mEccCos(std::cos(p.eccentricityAzimuthDeg * kPi / 180.0)),
      mEccSin(std::sin(p.eccentricityAzimuthDeg * kPi / 180.0)),
      mBound(p.fluctuation + p.eccentricity),
      mHarmonics(p.fluctuation > 0 ? std::min(p.fluctuationHarmonics, kMaxHarmonics) : 0),
      mColumns(1 + 2 * mHarmonics),
      mTMax(p.years + kMarginYears),
      mDt(1.0 / kSamplesPerYear),
      mInvDt(kSamplesPerYear),
      mFluctYears(p.fluctuationYears),
      mSeries(!p.widthsMm.empty()) {
    if (mBound >= 1) throw InputError("rings: fluctuation + eccentricity must stay below 1");

    yearWidths(p, seed);
    fluctuation(p, seed);
    integrate();
    packTables();
    inverseTables(p.widthMm);
}

void Rings::yearWidths(const RingsParams& p, uint64_t seed) {
    // Year knots of the mean width, w_j at t = j + ½, j = −1 .. years + margin.
    const int knotCount = mYears + static_cast<int>(kMarginYears) + 3;
    mYearWidth.resize(knotCount);
    for (int i = 0; i < knotCount; ++i) {
        const int j = i - 1;
        if (mSeries) {  // ring j's measured width (the first before the pith, the last beyond the bark)
            mYearWidth[i] = p.widthsMm[static_cast<size_t>(std::clamp(j, 0, static_cast<int>(p.widthsMm.size()) - 1))];
            continue;
        }
        const double tMid = std::max(0.0, j + 0.5);
        double w = p.widthMm;
        if (p.juvenile != 0) w *= 1.0 + p.juvenile * std::exp(-tMid / p.juvenileYears);
        if (p.widthJitter > 0) w *= 1.0 + p.widthJitter * toSigned(hashCell(seed, Stream::RingWidth, j));
        mYearWidth[i] = w;
    }
    if (mSeries) {
        // Measured rings: within ring j, w(t) runs from the width at its inner boundary to that at
        // its outer (each the narrower of the two rings meeting there) by a smooth step, plus a
        // bump 30u²(1 − u)² (zero with its slope at both ends, integral 1) scaled so that the
        // ring's width, ∫ w over the year, is exactly the measured one. The scale is >= 0 (the
        // boundaries are never wider than the ring), so w >= the narrowest ring, and w is C¹.
        mSeriesEdge.resize(knotCount);
        mSeriesBump.resize(knotCount - 1);
        for (int i = 0; i < knotCount; ++i) mSeriesEdge[i] = std::min(mYearWidth[std::max(0, i - 1)], mYearWidth[i]);
        for (int i = 0; i + 1 < knotCount; ++i)
            mSeriesBump[i] = mYearWidth[i] - 0.5 * (mSeriesEdge[i] + mSeriesEdge[i + 1]);
    }
}

void Rings::fluctuation(const RingsParams& p, uint64_t seed) {
    // Harmonic scales c_k: a 1/k spectrum whose worst case sums to ε_max (|u cos + v sin| <= √2).
    mHarmonicScale.assign(mHarmonics, 0.0);
    if (mHarmonics > 0) {
        double sum = 0;
        for (int k = 1; k <= mHarmonics; ++k) sum += 1.0 / k;
        for (int k = 1; k <= mHarmonics; ++k) mHarmonicScale[k - 1] = p.fluctuation / (k * std::sqrt(2.0) * sum);
    }

    // The fluctuation's knots: u_k, v_k hashed every fluctuation_years.
    if (mHarmonics > 0) {
        mKnotsPerColumn = static_cast<int64_t>(std::ceil(mTMax / mFluctYears)) + 3;
        mKnots.resize(static_cast<size_t>(mColumns - 1) * mKnotsPerColumn);
        for (int c = 1; c < mColumns; ++c)
            for (int64_t m = 0; m < mKnotsPerColumn; ++m)
                mKnots[static_cast<size_t>(c - 1) * mKnotsPerColumn + m] =
                    toSigned(hashCell(seed, Stream::Fluctuation, (c + 1) / 2, m, (c + 1) % 2));
    }
}

void Rings::integrate() {
    // The tables: integrals of w·coef, exact at the samples up to the quadrature (degree 7).
    mSamples = static_cast<int>(std::ceil(mTMax / mDt)) + 1;
    mValue.assign(static_cast<size_t>(mSamples) * mColumns, 0.0);
    mSlope.assign(static_cast<size_t>(mSamples) * mColumns, 0.0);
    auto integrand = [&](double t, int column) {
        const double w = widthAt(t);
        return column == 0 ? w : w * harmonicAt(column, t);
    };
    for (int n = 0; n < mSamples; ++n) {
        const double t = n * mDt;
        for (int c = 0; c < mColumns; ++c) {
            mSlope[n * mColumns + c] = integrand(t, c);
            if (n == 0) continue;
            const double a = t - mDt, half = 0.5 * mDt;
            double s = 0;
            for (int g = 0; g < 4; ++g) s += kGaussW[g] * integrand(a + half * (1 + kGaussX[g]), c);
            mValue[n * mColumns + c] = mValue[(n - 1) * mColumns + c] + half * s;
        }
    }
}

void Rings::packTables() {
    // Bounds: w(t) lies within its year knots, and 1 + ε >= 1 − b.
    mMinRadiusDt = *std::min_element(mYearWidth.begin(), mYearWidth.end()) * (1 - mBound);
    {
        double slope = mEccentricity;  // |∂ε/∂θ| <= Σ k·c_k·√2 + e
        for (int k = 1; k <= mHarmonics; ++k) slope += k * mHarmonicScale[k - 1] * std::sqrt(2.0);
        mAngularSlopeBound = slope / (1 - mBound);
    }

    // The interval table: per sample n and column c, {V(n), S(n)·dt, V(n+1), S(n+1)·dt}, so
    // that one pass over the columns gives all four Hermite inputs (and vectorises).
    mPacked.assign(static_cast<size_t>(mSamples - 1) * mColumns * 4, 0.0);
    for (int n = 0; n + 1 < mSamples; ++n)
        for (int c = 0; c < mColumns; ++c) {
            double* q = &mPacked[(static_cast<size_t>(n) * mColumns + c) * 4];
            q[0] = mValue[n * mColumns + c];
            q[1] = mSlope[n * mColumns + c] * mDt;
            q[2] = mValue[(n + 1) * mColumns + c];
            q[3] = mSlope[(n + 1) * mColumns + c] * mDt;
        }
    mMeanCubic.resize(mSamples - 1);
    for (int n = 0; n + 1 < mSamples; ++n) {
        const double* q = &mPacked[static_cast<size_t>(n) * mColumns * 4];  // column 0: R̄
        mMeanCubic[n] = HermiteCubic::of(q[0], q[1], q[2], q[3]);
    }

    // |∂²R/∂t²| of the Hermite table: per interval and column linear in u, so largest at an end;
    // the weights are bounded by 1 + e (column 0) and c_k (the harmonics). The search for T uses it
    // to know a Newton step's residual without evaluating it.
    {
        const double perYear2 = kSamplesPerYear * kSamplesPerYear;
        for (int n = 0; n + 1 < mSamples; ++n) {
            double bound = 0;
            for (int c = 0; c < mColumns; ++c) {
                const double* q = &mPacked[(static_cast<size_t>(n) * mColumns + c) * 4];
                const double at0 = -6 * q[0] - 4 * q[1] + 6 * q[2] - 2 * q[3];
                const double at1 = 6 * q[0] + 2 * q[1] - 6 * q[2] + 4 * q[3];
                const double weight = c == 0 ? 1 + mEccentricity : mHarmonicScale[(c - 1) / 2];
                bound += weight * std::max(std::fabs(at0), std::fabs(at1));
            }
            mRadiusDt2Bound = std::max(mRadiusDt2Bound, bound * perYear2);
        }
    }
}

void Rings::inverseTables(double widthMm) {
    // Inverse of R̄ on a uniform ρ grid.
    const double rhoMax = meanRadius(mTMax) * (1 + mBound) + 1.0;
    mDrho = std::max(1e-6, widthMm / 8.0);
    mInvDrho = 1.0 / mDrho;
    const int invCount = static_cast<int>(std::ceil(rhoMax / mDrho)) + 2;
    mInverseMean.resize(invCount);
    {
        int n = 0;
        for (int i = 0; i < invCount; ++i) {
            const double rho = i * mDrho;
            while (n + 1 < mSamples && mValue[(n + 1) * mColumns] < rho) ++n;
            if (n + 1 >= mSamples) {
                const double last = mValue[(mSamples - 1) * mColumns];
                mInverseMean[i] = mTMax + (rho - last) / mSlope[(mSamples - 1) * mColumns];
            } else {
                const double r0 = mValue[n * mColumns], r1 = mValue[(n + 1) * mColumns];
                mInverseMean[i] = (n + (r1 > r0 ? (rho - r0) / (r1 - r0) : 0.0)) * mDt;
            }
        }
    }

    // The start of the search for T in the general case: t on a (θ, ρ) grid, linear in between.
    if (!isCircular() && mColumns > 1) {
        mInvThetaCount = std::max(256, 16 * mHarmonics);
        mThetaToIndex = mInvThetaCount / kTwoPi;
        mInverse2d.resize(static_cast<size_t>(mInvThetaCount) * invCount);
        std::vector<double> radii(mSamples);
        for (int it = 0; it < mInvThetaCount; ++it) {
            const Angle a = angle(kTwoPi * it / mInvThetaCount);
            for (int n = 0; n < mSamples; ++n) {
                double r = 0;
                for (int c = 0; c < mColumns; ++c) r += a.weight[c] * mValue[n * mColumns + c];
                radii[n] = r;
            }
            int n = 0;
            for (int i = 0; i < invCount; ++i) {
                const double rho = i * mDrho;
                while (n + 1 < mSamples && radii[n + 1] < rho) ++n;
                double t;
                if (n + 1 >= mSamples) {
                    t = mTMax;
                } else {
                    const double r0 = radii[n], r1 = radii[n + 1];
                    t = (n + (r1 > r0 ? std::clamp((rho - r0) / (r1 - r0), 0.0, 1.0) : 0.0)) * mDt;
                }
                mInverse2d[static_cast<size_t>(it) * invCount + i] = t;
            }
        }
    }
}

double Rings::seriesWidthIntegral(int i, double x) const {
    // ∫₀ˣ a + (b − a)(3u² − 2u³) + β·30u²(1 − u)² du.
    const double a = mSeriesEdge[i], b = mSeriesEdge[i + 1], beta = mSeriesBump[i];
    const double x3 = x * x * x, x4 = x3 * x, x5 = x4 * x;
    return a * x + (b - a) * (x3 - 0.5 * x4) + beta * (10 * x3 - 15 * x4 + 6 * x5);
}

std::vector<double> Rings::latewoodStarts(const std::vector<double>& latewoodFractions) const {
    std::vector<double> starts(latewoodFractions.size(), 0.0);
    if (!mSeries) {
        for (size_t j = 0; j < starts.size(); ++j) starts[j] = 1.0 - latewoodFractions[j];
        return starts;
    }
    for (size_t j = 0; j < starts.size(); ++j) {
        const int i = std::min(static_cast<int>(j) + 1, static_cast<int>(mSeriesBump.size()) - 1);
        const double target = (1.0 - latewoodFractions[j]) * seriesWidthIntegral(i, 1.0);
        double lo = 0, hi = 1;  // the integral increases with x (w > 0): bisect to 1e-15 of a year
        for (int k = 0; k < 52; ++k) {
            const double mid = 0.5 * (lo + hi);
            (seriesWidthIntegral(i, mid) < target ? lo : hi) = mid;
        }
        starts[j] = 0.5 * (lo + hi);
    }
    return starts;
}

double Rings::widthAt(double t) const {
    if (mSeries) {
        const double fj = std::floor(t);
        const int i = std::clamp(static_cast<int>(fj) + 1, 0, static_cast<int>(mSeriesBump.size()) - 1);
        const double u = std::clamp(t - fj, 0.0, 1.0);
        const double q = u * (1 - u);
        return mSeriesEdge[i] + (mSeriesEdge[i + 1] - mSeriesEdge[i]) * smoothstep(u) + mSeriesBump[i] * 30 * q * q;
    }
    const double x = t - 0.5;
    const double fj = std::floor(x);
    const int i = std::clamp(static_cast<int>(fj) + 1, 0, static_cast<int>(mYearWidth.size()) - 2);
    const double u = std::clamp(x - fj, 0.0, 1.0);
    return mYearWidth[i] + (mYearWidth[i + 1] - mYearWidth[i]) * smoothstep(u);
}

double Rings::harmonicAt(int column, double t) const {
    // column 1 + 2(k−1) is u_k, 2 + 2(k−1) is v_k; knots every fluctuation_years.
    const double x = t / mFluctYears;
    const int64_t m = std::clamp<int64_t>(floorToInt(x), 0, mKnotsPerColumn - 2);
    const double u = x - static_cast<double>(m);
    const double* knots = &mKnots[static_cast<size_t>(column - 1) * mKnotsPerColumn];
    return knots[m] + (knots[m + 1] - knots[m]) * smoothstep(u);
}

double Rings::yearWidth(int j) const {
    const int i = std::clamp(j + 1, 0, static_cast<int>(mYearWidth.size()) - 1);
    return mYearWidth[i];
}

Rings::Angle Rings::angle(double thetaRad, double cosTheta, double sinTheta) const {
    Angle a;
    a.thetaRad = thetaRad;
    a.cosTheta = cosTheta;
    a.sinTheta = sinTheta;
    a.weight[0] = 1.0;
    a.weightDTheta[0] = 0.0;
    if (mEccentricity != 0) {
        // cos(θ − θe) and sin(θ − θe) from the angle-difference identities.
        const double c = cosTheta * mEccCos + sinTheta * mEccSin, s = sinTheta * mEccCos - cosTheta * mEccSin;
        a.weight[0] += mEccentricity * c;
        a.weightDTheta[0] = -mEccentricity * s;
    }
    // cos kθ, sin kθ by the Chebyshev recurrence.
    double cPrev = 1, sPrev = 0, c = a.cosTheta, s = a.sinTheta;
    for (int k = 1; k <= mHarmonics; ++k) {
        const double ck = mHarmonicScale[k - 1];
        a.weight[2 * k - 1] = ck * c;
        a.weight[2 * k] = ck * s;
        a.weightDTheta[2 * k - 1] = -k * ck * s;
        a.weightDTheta[2 * k] = k * ck * c;
        const double cNext = 2 * a.cosTheta * c - cPrev, sNext = 2 * a.cosTheta * s - sPrev;
        cPrev = c; sPrev = s; c = cNext; s = sNext;
    }
    return a;
}

namespace {
// Two doubles in one SSE2 register (GCC/Clang vector extension). Each lane is its own sum over
// the columns, in column order, so vectorising changes no result.
typedef double V2 __attribute__((vector_size(16)));

inline V2 load2(const double* p) {
    V2 v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
}

/// acc = Σ_k w[k]·q[4k .. 4k+3] (the four Hermite inputs of one direction).
inline void dotPacked(const double* w, const double* q, int columns, double out[4]) {
    V2 lo = {0, 0}, hi = {0, 0};
    for (int k = 0; k < columns; ++k) {
        const V2 wk = {w[k], w[k]};
        lo += wk * load2(q + 4 * k);
        hi += wk * load2(q + 4 * k + 2);
    }
    out[0] = lo[0]; out[1] = lo[1]; out[2] = hi[0]; out[3] = hi[1];
}

/// The same for two weight vectors at once.
inline void dotPacked2(const double* w, const double* wt, const double* q, int columns, double out[4],
                       double outT[4]) {
    V2 lo = {0, 0}, hi = {0, 0}, loT = {0, 0}, hiT = {0, 0};
    for (int k = 0; k < columns; ++k) {
        const V2 wk = {w[k], w[k]}, wtk = {wt[k], wt[k]};
        const V2 a = load2(q + 4 * k), b = load2(q + 4 * k + 2);
        lo += wk * a;
        hi += wk * b;
        loT += wtk * a;
        hiT += wtk * b;
    }
    out[0] = lo[0]; out[1] = lo[1]; out[2] = hi[0]; out[3] = hi[1];
    outT[0] = loT[0]; outT[1] = loT[1]; outT[2] = hiT[0]; outT[3] = hiT[1];
}
}  // namespace

// The cache fills are the rare path (a new row or direction): kept out of line, so that radial()
// stays small enough to inline into the search for T.
__attribute__((noinline)) void Rings::fillCache(int n, const Angle& a, Cache& c) const {
    double acc[4];
    dotPacked(a.weight, &mPacked[static_cast<size_t>(n) * mColumns * 4], mColumns, acc);
    c.n = n;
    c.r = HermiteCubic::of(acc[0], acc[1], acc[2], acc[3]);
}

__attribute__((noinline)) void Rings::fillThetaCache(int n, const Angle& a, Cache& c) const {
    double acc[4];
    dotPacked(a.weightDTheta, &mPacked[static_cast<size_t>(n) * mColumns * 4], mColumns, acc);
    c.nTheta = n;
    c.rTheta = HermiteCubic::of(acc[0], acc[1], acc[2], acc[3]);
}

Rings::Layer Rings::layerOnce(double t, const Angle& a) const {
    const double tc = t < 0 ? 0.0 : (t > mTMax ? mTMax : t);
    double u;
    const int n = sampleIndex(tc, u);
    double acc[4], accT[4];
    dotPacked2(a.weight, a.weightDTheta, &mPacked[static_cast<size_t>(n) * mColumns * 4], mColumns, acc, accT);
    const Hermite h = HermiteCubic::of(acc[0], acc[1], acc[2], acc[3]).at(u);
    const Hermite hT = HermiteCubic::of(accT[0], accT[1], accT[2], accT[3]).at(u);
    Layer out{h.value, h.derivative * kSamplesPerYear, hT.value};
    if (t != tc) {
        out.radiusMm += (t - tc) * out.dRdt;
        out.dRdTheta += (t - tc) * hT.derivative * kSamplesPerYear;
    }
    return out;
}

Rings::Layer Rings::radial(double t, const Angle& a, Cache& c) const {
    const double tc = t < 0 ? 0.0 : (t > mTMax ? mTMax : t);
    double u;
    const int n = sampleIndex(tc, u);
    if (c.n != n) fillCache(n, a, c);
    const Hermite h = c.r.at(u);
    Layer out{h.value, h.derivative * kSamplesPerYear, 0.0};
    if (t != tc) out.radiusMm += (t - tc) * out.dRdt;  // linear beyond the tables
    return out;
}

Rings::Layer Rings::layer(double t, const Angle& a, Cache& c) const {
    Layer out = radial(t, a, c);
    const double tc = t < 0 ? 0.0 : (t > mTMax ? mTMax : t);
    double u;
    const int n = sampleIndex(tc, u);
    if (c.nTheta != n) fillThetaCache(n, a, c);
    const Hermite h = c.rTheta.at(u);
    out.dRdTheta = h.value + (t - tc) * h.derivative * kSamplesPerYear;
    return out;
}

Rings::Jet Rings::jet(double t, double theta) const {
    const double c = std::cos(theta), s = std::sin(theta);
    const Angle a = angle(theta, c, s);
    // Second θ-derivatives of the weights: −k²·(the weight) for the harmonics, −e·cos(θ − θe).
    double w2[1 + 2 * kMaxHarmonics];
    w2[0] = -(a.weight[0] - 1.0);
    for (int k = 1; k <= mHarmonics; ++k) {
        w2[2 * k - 1] = -double(k) * k * a.weight[2 * k - 1];
        w2[2 * k] = -double(k) * k * a.weight[2 * k];
    }
    const double tc = std::clamp(t, 0.0, mTMax);
    double u;
    const int n = sampleIndex(tc, u);
    const double* q = &mPacked[static_cast<size_t>(n) * mColumns * 4];
    double p[3][4] = {};
    for (int k = 0; k < mColumns; ++k)
        for (int j = 0; j < 4; ++j) {
            p[0][j] += a.weight[k] * q[4 * k + j];
            p[1][j] += a.weightDTheta[k] * q[4 * k + j];
            p[2][j] += w2[k] * q[4 * k + j];
        }
    // Hermite basis and its first two derivatives in u.
    const double u2 = u * u, u3 = u2 * u;
    const double h[4] = {2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2};
    const double d1[4] = {6 * u2 - 6 * u, 3 * u2 - 4 * u + 1, -6 * u2 + 6 * u, 3 * u2 - 2 * u};
    const double d2[4] = {12 * u - 6, 6 * u - 4, -12 * u + 6, 6 * u - 2};
    auto comb = [&](const double* b, const double* v) { return b[0] * v[0] + b[1] * v[1] + b[2] * v[2] + b[3] * v[3]; };
    const double f = kSamplesPerYear;
    Jet j;
    j.r = comb(h, p[0]);
    j.rt = comb(d1, p[0]) * f;
    j.rtt = comb(d2, p[0]) * f * f;
    j.rth = comb(h, p[1]);
    j.rtth = comb(d1, p[1]) * f;
    j.rthth = comb(h, p[2]);
    return j;
}

double Rings::meanRadius(double t) const {
    if (t > mTMax || t < 0) {
        const double edge = t < 0 ? 0.0 : mTMax;
        return meanRadius(edge) + (t - edge) * meanWidth(edge);
    }
    double u;
    const int n = sampleIndex(t, u);
    return mMeanCubic[n].at(u).value;
}

double Rings::meanWidth(double t) const {
    const double tc = std::clamp(t, 0.0, mTMax);
    double u;
    const int n = sampleIndex(tc, u);
    return mMeanCubic[n].at(u).derivative * kSamplesPerYear;
}

Rings::Mean Rings::meanRadiusAndWidth(double t) const {
    if (t > mTMax || t < 0) return {meanRadius(t), meanWidth(t)};
    // Inside the tables both are the one Hermite segment's value and derivative.
    double u;
    const int n = sampleIndex(t, u);
    const Hermite h = mMeanCubic[n].at(u);
    return {h.value, h.derivative * kSamplesPerYear};
}

double Rings::meanGrowthTime(double rho) const {
    if (rho <= 0) return 0.0;
    const double x = rho * mInvDrho;
    const int i = std::min(static_cast<int>(x), static_cast<int>(mInverseMean.size()) - 2);
    const double f = x - i;
    const double start = mInverseMean[i] + (mInverseMean[i + 1] - mInverseMean[i]) * f;
    // The bracket: the grid's start t_i lies in the table interval [n, n + 1]·dt whose samples
    // enclose ρ_i (R̄ is exact at the samples and strictly increasing), so ρ in [ρ_i, ρ_(i+1)] has its
    // root in [floor(t_i/dt), floor(t_(i+1)/dt) + 1]·dt; beyond the grid it is unbounded above.
    const double lo = std::floor(mInverseMean[i] * kSamplesPerYear) * mDt;
    const double hi = f <= 1 ? (std::floor(mInverseMean[i + 1] * kSamplesPerYear) + 1) * mDt
                             : std::numeric_limits<double>::infinity();
    const double t = solveIncreasing(
        [this, rho](double t) {
            const Mean m = meanRadiusAndWidth(t);
            return std::pair{m.radiusMm - rho, m.widthMm};
        },
        start, lo, hi, 1e-11 * std::max(1.0, rho), std::numeric_limits<double>::infinity());
    return std::max(t, 0.0);
}

double Rings::growthTime(double rho, const Angle& a, Cache& cache) const {
    if (rho <= 0) return 0.0;
    if (mColumns == 1) {
        // No fluctuation: R = R̄(t)·weight0 (eccentricity only, or circular), inverted exactly.
        return meanGrowthTime(rho / a.weight[0]);
    }
    double t;
    {
        // Linear start from the (θ, ρ) grid.
        const int invCount = static_cast<int>(mInverseMean.size());
        // θ is in [0, 2π) (Angle's contract), so the index needs no wrapping but at the top.
        const double xt = a.thetaRad * mThetaToIndex;
        int i0 = std::clamp(static_cast<int>(xt), 0, mInvThetaCount - 1);
        const double ft = xt - i0;
        const int i1 = i0 + 1 == mInvThetaCount ? 0 : i0 + 1;
        const double xr = std::min(rho * mInvDrho, invCount - 1.000001);
        const int j = static_cast<int>(xr);
        const double fr = xr - j;
        const double* r0 = &mInverse2d[static_cast<size_t>(i0) * invCount];
        const double* r1 = &mInverse2d[static_cast<size_t>(i1) * invCount];
        const double t0 = r0[j] + (r0[j + 1] - r0[j]) * fr;
        const double t1 = r1[j] + (r1[j + 1] - r1[j]) * fr;
        t = t0 + (t1 - t0) * ft;
    }
    return solveIncreasing(
        [&](double t) {
            const Layer L = radial(t, a, cache);
            return std::pair{L.radiusMm - rho, L.dRdt};
        },
        t, 0.0, std::numeric_limits<double>::infinity(), 1e-10 * std::max(1.0, rho), mRadiusDt2Bound);
}

}  // namespace xylo
