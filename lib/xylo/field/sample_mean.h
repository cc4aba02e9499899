// How the field's samples of a pixel or a texel become its value: one accumulator for a slice's
// pixels and a surface texture's texels, so that a channel means the same in both.
#pragma once

#include <algorithm>
#include <vector>

#include "xylo/config/attributes.h"
#include "xylo/core/vec.h"
#include "xylo/shade/shading.h"

namespace xylo {

/// The mean of the samples of one pixel (a slice's) or texel (a surface texture's) that lie
/// inside the log, summed in the order they are added, in double (a mean is the sum times 1/n):
///  - a scalar or colour attribute: each component's sum divided by the number of samples;
///  - a direction (the fibre): the sum renormalised (its length is no value of the wood);
///  - with a fibre bound: the dive angle α = asin(−d · n) (docs/model.md, eq. 40: radians,
///    positive where the fibre goes into the wood as it rises) and the fibre's components along
///    the image's right and up, each the mean over the samples of its value at the sample.
/// The caller generates the samples (a slice's sub-grid of a plane, a texture's of a triangle);
/// `bind` names their value arrays, `begin` starts a pixel, `add` takes one sample inside.
class SampleMean {
public:
    /// The attributes whose means are asked for, in the order of bind()'s arrays.
    explicit SampleMean(std::vector<const Attribute*> attributes) : mAttributes(std::move(attributes)) {
        int at = 0;
        for (const Attribute* a : mAttributes) {
            mOffset.push_back(at);
            at += a->components();
        }
        mSum.assign(static_cast<size_t>(at), 0.0);
        mValues.assign(mAttributes.size(), nullptr);
    }

    /// The value arrays of the samples to come (components × samples each, in the attributes'
    /// order) and the fibre's (3 × samples; null: no dive or flow).
    void bind(const std::vector<const float*>& values, const float* fiber) {
        mValues = values;
        mFiber = fiber;
    }

    /// A new pixel, whose image plane has this unit normal (out of the wood), right and up.
    void begin(const Vec3d& normal, const Vec3d& right, const Vec3d& up) {
        mNormal = normal, mRight = right, mUp = up;
        std::fill(mSum.begin(), mSum.end(), 0.0);
        mDive = mFlowU = mFlowV = 0;
        mCount = 0;
    }

    /// Sample `s` of the bound arrays, which lies inside the log.
    void add(size_t s) {
        ++mCount;
        for (size_t a = 0; a < mAttributes.size(); ++a) {
            const int c = mAttributes[a]->components();
            const float* v = mValues[a] + static_cast<size_t>(c) * s;
            double* sum = mSum.data() + mOffset[a];
            for (int q = 0; q < c; ++q) sum[q] += v[q];
        }
        if (!mFiber) return;
        const Vec3d d{mFiber[3 * s], mFiber[3 * s + 1], mFiber[3 * s + 2]};
        mDive += diveAngle(d, mNormal);
        mFlowU += dot(d, mRight);
        mFlowV += dot(d, mUp);
    }

    /// The samples added since begin().
    int count() const { return mCount; }
    /// Component q of attribute a's mean (a scalar's or a colour's; a direction's renormalised).
    double mean(size_t a, int q) const {
        if (mAttributes[a]->kind == AttributeKind::Direction) return direction(a)[q];
        return mSum[mOffset[a] + q] * (1.0 / mCount);
    }
    /// Attribute a's sum renormalised (a direction's mean).
    Vec3d direction(size_t a) const {
        const double* s = mSum.data() + mOffset[a];
        return normalize(Vec3d{s[0], s[1], s[2]});
    }
    /// The mean dive angle α over the samples, radians.
    double dive() const { return mDive * (1.0 / mCount); }
    /// The mean of the fibre's components along the image's right and up.
    double flowU() const { return mFlowU * (1.0 / mCount); }
    double flowV() const { return mFlowV * (1.0 / mCount); }

private:
    std::vector<const Attribute*> mAttributes;
    std::vector<int> mOffset;  // where each attribute's sums start
    std::vector<double> mSum;
    std::vector<const float*> mValues;
    const float* mFiber = nullptr;
    Vec3d mNormal, mRight, mUp;
    double mDive = 0, mFlowU = 0, mFlowV = 0;
    int mCount = 0;
};

}  // namespace xylo
