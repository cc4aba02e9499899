// The grain: analytic spiral, wavy and interlocked terms, and the exactly integrated noise.
#include "xylo/model/grain.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "xylo/core/error.h"
#include "xylo/core/hash.h"
#include "xylo/core/simd.h"
#include "xylo/core/smooth.h"
#include "xylo/core/vec.h"

namespace xylo {

namespace {
constexpr size_t kMaxNoiseKnots = 64u << 20;  // 512 MB of doubles: a scale this fine is a mistake
}

size_t Grain::noiseKnots(const GrainParams& p, double meanWidthMm, double tMaxYears, double lengthMm) {
    if (p.noise.max <= 0) return 0;
    double total = 0;
    for (int o = 0; o < p.noise.octaves; ++o) {
        const double rows = std::ceil(tMaxYears / std::ldexp(p.noise.scaleMm / meanWidthMm, -o)) + 2;
        const double cols = std::ceil(lengthMm / std::ldexp(p.noise.scaleMm, -o)) + 2;
        total += rows * cols;
    }
    if (total > static_cast<double>(kMaxNoiseKnots))
        throw InputError("grain.noise.scale_mm: " + (std::ostringstream() << p.noise.scaleMm).str() +
                         " mm is too fine for this log (" + std::to_string(static_cast<int64_t>(total)) +
                         " noise knots, over 64 M); use a larger scale or fewer grain.noise.octaves");
    return static_cast<size_t>(total);
}

Grain::Grain(const GrainParams& p, double meanWidthMm, double tMaxYears, double lengthMm, uint64_t seed)
    : mP(p), mLengthMm(lengthMm), mTMax(tMaxYears) {
    noiseKnots(p, meanWidthMm, tMaxYears, lengthMm);  // refuse before allocating
    if (p.noise.max > 0 && p.noise.octaves > kMaxOctaves)
        throw InputError("grain.noise.octaves: at most " + std::to_string(kMaxOctaves));
    mWavyK = p.wavy.wavelengthMm > 0 ? kTwoPi / p.wavy.wavelengthMm : 0.0;
    mWavyAOverK = mWavyK > 0 ? p.wavy.amplitude / mWavyK : 0.0;
    mWavyCos0 = std::cos(p.wavy.phase);
    mInterK = p.interlocked.periodYears > 0 ? kTwoPi / p.interlocked.periodYears : 0.0;
    mStraight = p.spiral == 0 && p.spiralPerYear == 0 && p.wavy.amplitude == 0 && p.interlocked.amplitude == 0 &&
                p.noise.max == 0;
    if (p.noise.max <= 0) return;

    double norm = 0;
    for (int o = 0; o < p.noise.octaves; ++o) norm += std::ldexp(1.0, -o);
    for (int o = 0; o < p.noise.octaves; ++o) {
        Octave oc;
        oc.dy = std::ldexp(p.noise.scaleMm, -o);
        oc.dt = std::ldexp(p.noise.scaleMm / meanWidthMm, -o);
        oc.amplitude = p.noise.max * std::ldexp(1.0, -o) / norm;
        oc.invDt = 1.0 / oc.dt;
        oc.invDy = 1.0 / oc.dy;
        oc.rows = static_cast<int>(std::ceil(tMaxYears / oc.dt)) + 2;
        oc.cols = static_cast<int>(std::ceil(lengthMm / oc.dy)) + 2;
        // Column-major ([col][row]), so the two rows an evaluation blends sit side by side.
        oc.value.resize(static_cast<size_t>(oc.rows) * oc.cols);
        oc.prefix.resize(oc.value.size());
        for (int i = 0; i < oc.rows; ++i) {
            auto at = [&](int j) { return static_cast<size_t>(j) * oc.rows + i; };
            for (int j = 0; j < oc.cols; ++j) oc.value[at(j)] = toSigned(hashCell(seed, Stream::GrainNoise, o, i, j));
            // ∫ over one cell of a smoothstep interpolant is the mean of its end values.
            oc.prefix[at(0)] = 0;
            for (int j = 1; j < oc.cols; ++j)
                oc.prefix[at(j)] = oc.prefix[at(j - 1)] + 0.5 * oc.dy * (oc.value[at(j - 1)] + oc.value[at(j)]);
        }
        mOctaves.push_back(std::move(oc));
    }
}

Grain::Axial Grain::axial(double y) const {
    Axial a;
    if (mP.wavy.amplitude != 0) {
        const double arg = mWavyK * y + mP.wavy.phase;
        a.wavyPhiMm = mWavyAOverK * (mWavyCos0 - std::cos(arg));
        a.wavyDPhiDy = mP.wavy.amplitude * std::sin(arg);
    }
    const double yc = std::clamp(y, 0.0, mLengthMm);
    for (size_t o = 0; o < mOctaves.size(); ++o) {
        const Octave& oc = mOctaves[o];
        const double xy = yc * oc.invDy;
        const int j = std::min(static_cast<int>(xy), oc.cols - 2);
        const double uy = xy - j;
        a.col[o] = j;
        a.uy[o] = uy;
        a.sy[o] = smoothstep(uy);
        a.iy[o] = smoothstepIntegral(uy);
    }
    return a;
}

Grain::NoiseEval Grain::evalNoise(double t, double y, const Axial& axial) const {
    NoiseEval out{0, 0, 0};
    const double tc = std::clamp(t, 0.0, mTMax);
    for (size_t o = 0; o < mOctaves.size(); ++o) {
        const Octave& oc = mOctaves[o];
        const double xt = tc * oc.invDt;
        const int i = std::min(static_cast<int>(xt), oc.rows - 2);
        const double ut = xt - i;
        const double st = smoothstep(ut), dst = smoothstepDerivative(ut) * oc.invDt;
        const int j = axial.col[o];
        const double uy = axial.uy[o], sy = axial.sy[o], iy = axial.iy[o];
        // Both rows at once: lane r is row i + r.
        const size_t base = static_cast<size_t>(j) * oc.rows + i;
        const simd::D2 v0 = simd::load(&oc.value[base]), v1 = simd::load(&oc.value[base + oc.rows]);
        const simd::D2 dv = simd::sub(v1, v0);
        const simd::D2 fv = simd::add(v0, simd::mul(dv, simd::splat(sy)));
        const simd::D2 iv = simd::add(simd::load(&oc.prefix[base]),
                                      simd::mul(simd::splat(oc.dy), simd::add(simd::mul(v0, simd::splat(uy)),
                                                                              simd::mul(dv, simd::splat(iy)))));
        double f[2], integral[2];
        simd::store(f, fv);
        simd::store(integral, iv);
        out.value += oc.amplitude * (f[0] + (f[1] - f[0]) * st);
        out.integral += oc.amplitude * (integral[0] + (integral[1] - integral[0]) * st);
        out.integralDt += oc.amplitude * (integral[1] - integral[0]) * dst;
    }
    if (y > mLengthMm) out.integral += out.value * (y - mLengthMm);  // continue linearly past the table
    if (y < 0) out.integral += out.value * y;
    return out;
}

double Grain::noise(double t, double y) const { return mOctaves.empty() ? 0.0 : evalNoise(t, y, axial(y)).value; }

Grain::Phase Grain::phase(double t, double y, const Axial& axial) const {
    Phase out{0, 0, 0};
    if (mStraight) return out;
    // Spiral with its trend, and interlocked: both constant along y, so Φ = g(t)·y.
    double g = mP.spiral + mP.spiralPerYear * t;
    double dgdt = mP.spiralPerYear;
    if (mP.interlocked.amplitude != 0) {
        const double arg = mInterK * t + mP.interlocked.phase;
        g += mP.interlocked.amplitude * std::sin(arg);
        dgdt += mP.interlocked.amplitude * mInterK * std::cos(arg);
    }
    out.phiMm = g * y;
    out.dPhiDt = dgdt * y;
    out.dPhiDy = g;
    if (mP.wavy.amplitude != 0) {
        out.phiMm += axial.wavyPhiMm;
        out.dPhiDy += axial.wavyDPhiDy;
    }
    if (!mOctaves.empty()) {
        const NoiseEval n = evalNoise(t, y, axial);
        out.phiMm += n.integral;
        out.dPhiDt += n.integralDt;
        out.dPhiDy += n.value;
    }
    return out;
}

}  // namespace xylo
