// The growth layers' smooth deformation D(θ, y) (docs/model.md "Deformed layers"): a uniform
// cubic B-spline of control values over a rectangle of (θ, y), clamped beyond it, by which
// every layer lies farther out: the layer of time t passes through r = R(t, θ) − τy + D(θ, y).
// A photographed block's wavy rings are such a shift (`xylo fit --block` fits one).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "xylo/config/config.h"

namespace xylo {

class LayerShift {
public:
    /// From the config's rings.deformation_* keys (validated by the loader); off when empty.
    explicit LayerShift(const RingsParams& p);
    /// The same from a grid: `columns` control values per row of θ, rows along y.
    LayerShift(std::vector<double> controlsMm, int columns, double theta0Rad, double theta1Rad, double y0Mm,
               double y1Mm);

    bool on() const { return !mC.empty(); }
    struct Value {
        double dMm = 0, dTheta = 0, dY = 0;  ///< D and its partial derivatives (mm per radian, per mm)
    };
    /// D at θ (radians, any turn: wrapped to (−π, π]) and y.
    Value at(double thetaRad, double yMm) const;
    /// max |D| over every θ and y (a bound: the largest control's size); of a config's keys.
    double bound() const { return mBound; }
    static double bound(const RingsParams& p) {
        double b = 0;
        for (double v : p.deformationMm) b = std::max(b, std::fabs(v));
        return b;
    }
    /// The B-spline's weights of the four controls along one axis at u ∈ [0, n − 1] (clamped),
    /// with their derivatives; `first` is the first control's index (for the fit's design).
    static void weights(double u, int n, int& first, double w[4], double dw[4]);

private:
    std::vector<double> mC;
    int mCols = 0, mRows = 0;
    double mT0 = 0, mT1 = 0, mY0 = 0, mY1 = 0, mBound = 0;
};

}  // namespace xylo
