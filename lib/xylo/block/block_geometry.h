// The block fit's shared geometry (internal to block/): the pith line's parameters, a point's
// radius and in-face gradient about it, a refined solution and its rings.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "xylo/block/block_faces.h"
#include "xylo/core/vec.h"

namespace xylo::block {

/// The pith line's parameters: where it crosses y = 0 (px, pz) and its slopes (tx, tz): the
/// direction is (tx, 1, tz) normalised.
struct Pith {
    double v[4] = {0, 0, 0, 0};
};

/// The radial distance of a block point from the pith line, in any scalar type.
template <typename T>
T radiusOf(const T* pith, const Vec3d& p) {
    const T dx = pith[2], dz = pith[3];
    const T n2 = dx * dx + T(1) + dz * dz;
    const T vx = T(p.x) - pith[0], vy = T(p.y), vz = T(p.z) - pith[1];
    const T h = vx * dx + vy + vz * dz;  // (v · (tx, 1, tz)), unnormalised
    const T perp2 = vx * vx + vy * vy + vz * vz - h * h / n2;
    return sqrt(perp2 + T(1e-18));
}

inline double radiusOf(const Pith& p, const Vec3d& q) { return radiusOf<double>(p.v, q); }

/// The in-face gradient's length of the radius at p on a face of normal n: the radial distance
/// to a ring over it is the distance within the face (to first order).
template <typename T>
T inFaceGradient(const T* pith, const Vec3d& p, const Vec3d& n) {
    const T dx = pith[2], dz = pith[3];
    const T n2 = dx * dx + T(1) + dz * dz;
    const T vx = T(p.x) - pith[0], vy = T(p.y), vz = T(p.z) - pith[1];
    const T h = (vx * dx + vy + vz * dz) / n2;
    const T ux = vx - h * dx, uy = vy - h, uz = vz - h * dz;  // the radial vector
    const T u2 = ux * ux + uy * uy + uz * uz + T(1e-18);
    const T un = ux * n.x + uy * n.y + uz * n.z;
    return sqrt(T(1) - un * un / u2 + T(0.01));  // bounded below: a face tangent to a ring
}

/// One refined solution.
struct Solution {
    Pith pith;
    std::vector<double> rho;
    double rmsMm = 0, rmsRings = 1e9;
    int iterations = 0;
    bool converged = false;
};

inline int nearestRing(const std::vector<double>& rho, double r) {
    const auto it = std::lower_bound(rho.begin(), rho.end(), r);
    if (it == rho.begin()) return 0;
    if (it == rho.end()) return static_cast<int>(rho.size()) - 1;
    const int k = static_cast<int>(it - rho.begin());
    return (r - rho[k - 1] < rho[k] - r) ? k - 1 : k;
}

/// The symmetric RMS distance, in pixels, between the maps' boundary lines and the solution's
/// on every face with a map (block_fit.cpp).
double chamferOf(const Solution& s, const std::vector<BlockFace>& faces, const Vec3d& size);

/// The growth layers' deformation fitted to the boundary points about the pith, with the rings'
/// radii (block_layers.cpp): D(θ, h), θ about the pith from the direction toward the block's
/// centre, h the height along the pith from the block's centre (the config's θ, and its y less
/// half the log's length: block_fit.cpp placementOf).
struct LayerFit {
    std::vector<double> controlsMm;   ///< row-major, rows along h
    int columns = 0;
    double theta0Deg = 0, theta1Deg = 0, h0Mm = 0, h1Mm = 0;
    std::vector<double> rho;          ///< the boundaries' radii with the deformation
    double rmsMm = 0, plainRmsMm = 0; ///< the points' radial RMS with it and before
    int lines = 0;                    ///< the map lines the points lie on
    bool ok = false;
};

/// With the pith held, the rings' radii and the deformation D(θ, h) that put the points
/// nearest their rings, r − D(θ, h) = ρ_k, by Ceres (Huber loss), points reassigned to their
/// nearest ring between solves. D is a cubic B-spline of `columns` × `rows` controls over the
/// block's θ and h (10 % wider), smooth (far stiffer along h than across θ) and near zero where
/// no point sees it. Not ok for a pith by or in the block, or too few rings or points.
LayerFit fitLayers(const std::vector<RingPixel>& points, const Pith& pith, const std::vector<double>& rho,
                   const Vec3d& size, int columns, int rows);

}  // namespace xylo::block
