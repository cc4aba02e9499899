// The layers' B-spline deformation.
#include "xylo/model/layer_shift.h"

#include <algorithm>
#include <cmath>

#include "xylo/core/vec.h"

namespace xylo {

LayerShift::LayerShift(const RingsParams& p)
    : LayerShift(p.deformationMm, p.deformationColumns, p.deformationThetaDeg[0] * kPi / 180,
                 p.deformationThetaDeg[1] * kPi / 180, p.deformationYMm[0], p.deformationYMm[1]) {}

LayerShift::LayerShift(std::vector<double> c, int columns, double t0, double t1, double y0, double y1)
    : mC(std::move(c)), mCols(columns), mT0(t0), mT1(t1), mY0(y0), mY1(y1) {
    if (mC.empty() || mCols <= 0) {
        mC.clear();
        return;
    }
    mRows = static_cast<int>(mC.size()) / mCols;
    for (double v : mC) mBound = std::max(mBound, std::fabs(v));
}

void LayerShift::weights(double u, int n, int& first, double w[4], double dw[4]) {
    // Uniform cubic B-spline with the end controls repeated (clamped indices): C² inside, its
    // value the end controls' blend at the ends, constant beyond (u clamped).
    u = std::clamp(u, 0.0, n - 1.0);
    int i = std::min(static_cast<int>(u), std::max(0, n - 2));
    const double s = u - i;
    const double s2 = s * s, s3 = s2 * s;
    w[0] = (1 - 3 * s + 3 * s2 - s3) / 6;
    w[1] = (4 - 6 * s2 + 3 * s3) / 6;
    w[2] = (1 + 3 * s + 3 * s2 - 3 * s3) / 6;
    w[3] = s3 / 6;
    dw[0] = (-3 + 6 * s - 3 * s2) / 6;
    dw[1] = (-12 * s + 9 * s2) / 6;
    dw[2] = (3 + 6 * s - 9 * s2) / 6;
    dw[3] = 3 * s2 / 6;
    first = i - 1;  // controls first .. first + 3, clamped to [0, n − 1] by the caller
}

LayerShift::Value LayerShift::at(double thetaRad, double yMm) const {
    Value v;
    if (mC.empty()) return v;
    const double th = wrapPi(thetaRad);
    const double su = mCols > 1 ? (mCols - 1) / (mT1 - mT0) : 0, sv = mRows > 1 ? (mRows - 1) / (mY1 - mY0) : 0;
    const double u = (th - mT0) * su, w = (yMm - mY0) * sv;
    const bool inU = u > 0 && u < mCols - 1, inW = w > 0 && w < mRows - 1;  // beyond: constant
    double wu[4], dwu[4], ww[4], dww[4];
    int iu, iw;
    weights(u, mCols, iu, wu, dwu);
    weights(w, mRows, iw, ww, dww);
    for (int a = 0; a < 4; ++a) {
        const int row = std::clamp(iw + a, 0, mRows - 1);
        for (int b = 0; b < 4; ++b) {
            const int col = std::clamp(iu + b, 0, mCols - 1);
            const double c = mC[static_cast<size_t>(row) * mCols + col];
            v.dMm += ww[a] * wu[b] * c;
            v.dTheta += ww[a] * dwu[b] * c;
            v.dY += dww[a] * wu[b] * c;
        }
    }
    v.dTheta = inU ? v.dTheta * su : 0;
    v.dY = inW ? v.dY * sv : 0;
    return v;
}

}  // namespace xylo
