// The ring profile and the material of one end-face point (docs/model.md "End-face attributes"):
// earlywood→latewood smooth step, heartwood/sapwood, colour and density mixing.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/core/smooth.h"
#include "xylo/core/vec.h"

namespace xylo {

class RingProfile {
public:
    RingProfile(const RingsParams& rings, const ColorParams& color, const DensityParams& density)
        : mLate(1.0 - rings.latewoodFraction),
          mTransition(rings.transition),
          mHeartEnd(static_cast<double>(rings.years - rings.sapwoodYears)),
          mHeartTransition(rings.heartwoodTransitionYears),
          mEarlyRefl(rings.earlywoodReflectance),
          mLateRefl(rings.latewoodReflectance),
          mColor(color),
          mDensity(density) {}

    /// Latewood weight λ in [0, 1] at growth time t: a smooth step of width `transition`
    /// centred where the latewood starts; abrupt at the ring boundary (f = 0).
    double latewood(double tYears) const {
        const double whole = fastFloor(tYears);
        const double f = tYears - whole;
        double late = mLate, transition = mTransition;
        if (!mRingLate.empty()) {
            const size_t j = static_cast<size_t>(std::clamp(whole, 0.0, static_cast<double>(mRingLate.size() - 1)));
            late = mRingLate[j];
            transition = mRingTransition[j];
        }
        if (transition <= 0) return f >= late ? 1.0 : 0.0;
        return smoothstepClamped((f - late) / transition + 0.5);
    }

    /// Each ring's own latewood start (a fraction of its year; Rings::latewoodStarts), for
    /// measured earlywood and latewood widths. The transition is narrowed where a ring's
    /// earlywood or latewood is shorter than half of it (to 2·min(start, 1 − start)).
    void setRingLatewood(const std::vector<double>& starts) {
        mRingLate = starts;
        mRingTransition.resize(starts.size());
        for (size_t j = 0; j < starts.size(); ++j)
            mRingTransition[j] = std::min(mTransition, 2 * std::min(starts[j], 1 - starts[j]));
    }

    /// Heartwood weight in [0, 1]: 1 well inside the heartwood, 0 in the sapwood.
    double heartwood(double tYears) const {
        if (mHeartEnd <= 0) return 0.0;
        if (mHeartTransition <= 0) return tYears < mHeartEnd ? 1.0 : 0.0;
        return 1.0 - smoothstepClamped((tYears - mHeartEnd) / mHeartTransition + 0.5);
    }

    double ringReflectance(double latewood) const { return mEarlyRefl + (mLateRefl - mEarlyRefl) * latewood; }

    double densityGcm3(double latewood) const {
        return mDensity.earlywoodGcm3 + (mDensity.latewoodGcm3 - mDensity.earlywoodGcm3) * latewood;
    }

    /// Albedo before the reflectance modulation: earlywood/latewood mix, tinted in the heartwood.
    Rgb baseColor(double latewood, double heartwood) const {
        Rgb c;
        for (int i = 0; i < 3; ++i) {
            const double mix = mColor.earlywoodRgb[i] + (mColor.latewoodRgb[i] - mColor.earlywoodRgb[i]) * latewood;
            c[i] = mix * (1.0 + (mColor.heartwoodRgb[i] - 1.0) * heartwood);
        }
        return c;
    }

private:
    double mLate, mTransition, mHeartEnd, mHeartTransition;
    std::vector<double> mRingLate, mRingTransition;  ///< per ring, when measured
    double mEarlyRefl, mLateRefl;
    ColorParams mColor;
    DensityParams mDensity;
};

}  // namespace xylo
