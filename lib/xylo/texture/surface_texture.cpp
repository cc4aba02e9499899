// Texels baked from the wood field over a part's atlas (atlas.cpp), the render mesh of its charts,
// and the textures' images.
#include "xylo/texture/surface_texture.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>
#include <cstdint>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "xylo/config/attributes.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/field/sample_mean.h"
#include "xylo/field/wood_field.h"
#include "xylo/image/png.h"

namespace xylo {

namespace {
constexpr double kCreaseDeg = 30;  // renderMesh: normals further apart than this are a hard edge
}

RenderMesh renderMesh(const TriangleMesh& mesh, const UvAtlas& atlas) {
    RenderMesh r;
    // Corners share a vertex when they have the point and the chart (own UVs: the UV and the
    // handedness) and their triangles' normals lie within kCreaseDeg of the first one's there.
    const double creaseCos = std::cos(kCreaseDeg * M_PI / 180);
    std::map<std::tuple<uint32_t, int32_t, double, double>, std::vector<uint32_t>> verticesOf;
    std::vector<Vec3d> tangentSum, firstNormal;
    r.indices.reserve(mesh.triangles.size() * 3);
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const int32_t chart = atlas.triangleChart[t];
        const auto& tri = mesh.triangles[t];
        const Vec3d n = triangleNormal(mesh, static_cast<uint32_t>(t));  // |n| is twice the area
        const Vec3d unit = length(n) > 0 ? normalize(n) : n;
        const Vec3d& dX = atlas.ownUvs ? atlas.texelFrame[t][1] : atlas.charts[chart].uPart;
        const Vec3d tangent = atlas.ownUvs ? (length(dX) > 0 ? normalize(dX) * length(n) : Vec3d{}) : dX;
        for (int k = 0; k < 3; ++k) {
            const Vec2d& uv = atlas.cornerUv[t][k];
            const auto key = atlas.ownUvs ? std::make_tuple(tri[k], static_cast<int32_t>(atlas.tangentW[t]), uv.x, uv.y)
                                          : std::make_tuple(tri[k], chart, 0.0, 0.0);
            std::vector<uint32_t>& candidates = verticesOf[key];
            uint32_t v = UINT32_MAX;
            for (uint32_t c : candidates)
                if (dot(firstNormal[c], unit) >= creaseCos) {
                    v = c;
                    break;
                }
            if (v == UINT32_MAX) {
                v = static_cast<uint32_t>(r.positions.size());
                candidates.push_back(v);
                r.positions.push_back(mesh.points[tri[k]]);
                r.normals.push_back(Vec3d{});
                firstNormal.push_back(unit);
                tangentSum.push_back(Vec3d{});
                r.uvs.push_back(uv);
                r.tangents.push_back({0, 0, 0, static_cast<double>(atlas.tangentW[t])});
            }
            r.normals[v] += n;
            if (atlas.ownUvs) tangentSum[v] += tangent;
            else tangentSum[v] = tangent;
            r.indices.push_back(v);
        }
    }
    for (size_t v = 0; v < r.positions.size(); ++v) {
        const Vec3d n = normalize(r.normals[v]);
        r.normals[v] = n;
        Vec3d tg = tangentSum[v] - n * dot(tangentSum[v], n);
        if (!(length(tg) > 1e-12 * std::max(1.0, length(tangentSum[v])))) {
            // No direction from the UVs (triangles of no UV area) or along the normal: any unit
            // vector in the surface, so that TANGENT stays valid.
            const Vec3d axis = std::fabs(n.x) < 0.9 ? Vec3d{1, 0, 0} : Vec3d{0, 1, 0};
            tg = axis - n * dot(axis, n);
        }
        tg = normalize(tg);
        r.tangents[v][0] = tg.x, r.tangents[v][1] = tg.y, r.tangents[v][2] = tg.z;
    }
    return r;
}

namespace {

// The planes of a texture, in this order (surface_texture.h says what each holds).
enum { kR, kG, kB, kFx, kFy, kFz, kAu, kAv, kStrength, kVessel, kRay, kDive, kInside, kPlanes };
const char* const kPlaneNames[kPlanes] = {"color.R",      "color.G",      "color.B",  "fiber.X",
                                          "fiber.Y",      "fiber.Z",      "anisotropy.U", "anisotropy.V",
                                          "anisotropy.strength", "vessel.V", "ray.V",    "dive.V",
                                          "inside.V"};

// Texel lines of a chart: its rows, or its columns where v runs closer to the tree axis than u
// (the field shares a column among consecutive points of equal x and z). A task takes a band of
// kBand lines and goes along them kChunk texels at a time: each chunk's samples go to the field
// together, line by line (runs along a line: shared columns), so that the field's blocks are
// compact tiles of the surface as a slice's are, not strips along one line; its texels are
// written to the image at once.
constexpr int kBand = 8, kChunk = 8;

struct TexelTask {
    int chart, first, span;
    bool alongV;
};

std::vector<TexelTask> texelTasks(const UvAtlas& atlas, const Placement& placement) {
    std::vector<TexelTask> tasks;
    for (size_t ci = 0; ci < atlas.charts.size(); ++ci) {
        const UvChart& c = atlas.charts[ci];
        const bool alongV = !atlas.ownUvs && std::fabs(placement.dirToLog(c.vPart).y) > std::fabs(placement.dirToLog(c.uPart).y);
        const int from = alongV ? c.x0Px : c.y0Px, to = from + (alongV ? c.widthPx : c.heightPx);
        for (int l = from; l < to; l += kBand) tasks.push_back({static_cast<int>(ci), l, std::min(kBand, to - l), alongV});
    }
    return tasks;
}

/// One thread's baking of tasks: the chunks of a task's lines, their sample points and
/// footprints, the field's values at them, and each texel's mean (SampleMean, as a slice's
/// pixel) with its tangent frame into the image's planes.
class TexelBaker {
public:
    TexelBaker(const WoodField& field, const TriangleMesh& mesh, const Placement& placement, const UvAtlas& atlas,
               int k, float* const* planes)
        : mField(field), mMesh(mesh), mPlacement(placement), mAtlas(atlas), mK(k), mPlanes(planes),
          mColor(attribute("color")), mFiber(attribute("fiber")), mVessel(attribute("vessel")), mRay(attribute("ray")),
          mHaveVessels(mVessel.availableIn(field.config())), mHaveRays(mRay.availableIn(field.config())),
          mMean(averaged()), mStepMm((1.0 / atlas.texelsPerMm) / k) {}

    /// Bakes the task's texels; returns how many were covered.
    uint64_t run(const TexelTask& task) {
        const UvChart& c = mAtlas.charts[task.chart];
        findTexels(task, c);
        uint64_t covered = 0;
        const int from = task.alongV ? c.y0Px : c.x0Px, to = from + (task.alongV ? c.heightPx : c.widthPx);
        size_t cursor[kBand] = {};
        for (int p0 = from; p0 < to; p0 += kChunk) {
            // The chunk's texels: line j's from first[j], count[j] of them.
            size_t n = 0;
            for (int j = 0; j < task.span; ++j) {
                mFirst[j] = cursor[j];
                while (cursor[j] < mXs[j].size() && mXs[j][cursor[j]] < p0 + kChunk) ++cursor[j];
                mCount[j] = cursor[j] - mFirst[j];
                mBase[j] = n;
                n += mCount[j] * mK * mK;
            }
            if (n == 0) continue;
            placeSamples(task, c, n);
            sampleField(n);
            covered += writeTexels(task, c);
        }
        return covered;
    }

private:
    // The attributes a texel averages, in this order: colour, fibre, then vessels and rays where
    // the config has them.
    std::vector<const Attribute*> averaged() const {
        std::vector<const Attribute*> a = {&mColor, &mFiber};
        if (mHaveVessels) a.push_back(&mVessel);
        if (mHaveRays) a.push_back(&mRay);
        return a;
    }

    /// The covered texels of each line of the task, in order along it.
    void findTexels(const TexelTask& task, const UvChart& c) {
        const int W = mAtlas.widthPx;
        for (int j = 0; j < task.span; ++j) mXs[j].clear();
        const int32_t* chartOf = mAtlas.texelChart.data();
        if (task.alongV) {
            for (int y = c.y0Px; y < c.y0Px + c.heightPx; ++y) {
                const int32_t* row = chartOf + static_cast<size_t>(y) * W + task.first;
                for (int j = 0; j < task.span; ++j)
                    if (row[j] == task.chart) mXs[j].push_back(y);
            }
        } else {
            for (int j = 0; j < task.span; ++j) {
                const int32_t* row = chartOf + static_cast<size_t>(task.first + j) * W;
                for (int x = c.x0Px; x < c.x0Px + c.widthPx; ++x)
                    if (row[x] == task.chart) mXs[j].push_back(x);
            }
        }
    }

    /// For texel ti of line j and sub-grid cell (sx, sy), its sample: line j's sub-lines in turn
    /// (across the line), each along the line.
    size_t sampleIndex(bool alongV, int j, size_t ti, int sx, int sy) const {
        return mBase[j] + (alongV ? (static_cast<size_t>(sx) * mCount[j] + ti) * mK + sy
                                  : (static_cast<size_t>(sy) * mCount[j] + ti) * mK + sx);
    }

    void texelOf(const TexelTask& task, int j, size_t ti, int& x, int& y) const {
        const int along = mXs[j][mFirst[j] + ti], line = task.first + j;
        x = task.alongV ? line : along;
        y = task.alongV ? along : line;
    }

    /// The chunk's sample points on the surface, in the log frame, with their footprints.
    void placeSamples(const TexelTask& task, const UvChart& c, size_t n) {
        const int k = mK;
        mPoints.resize(n);
        mFootprints.resize(n);
        for (int j = 0; j < task.span; ++j)
            for (size_t ti = 0; ti < mCount[j]; ++ti) {
                int x, y;
                texelOf(task, j, ti, x, y);
                const uint32_t t = static_cast<uint32_t>(mAtlas.texelTriangle[static_cast<size_t>(y) * mAtlas.widthPx + x]);
                if (mAtlas.ownUvs) {
                    // The triangle's affine map of texel positions; its sub-grid cell's sides.
                    const auto& f = mAtlas.texelFrame[t];
                    Footprint fp;
                    fp.halfAxis[0] = mPlacement.dirToLog(f[1]) * (0.5 / k);
                    fp.halfAxis[1] = mPlacement.dirToLog(-f[2]) * (0.5 / k);
                    for (int sy = 0; sy < k; ++sy)
                        for (int sx = 0; sx < k; ++sx) {
                            const Vec3d pPart = f[0] + f[1] * (x + (sx + 0.5) / k) + f[2] * (y + (sy + 0.5) / k);
                            const size_t si = sampleIndex(task.alongV, j, ti, sx, sy);
                            mPoints[si] = mPlacement.toLog(pPart);
                            mFootprints[si] = fp;
                        }
                    continue;
                }
                const auto& tri = mMesh.triangles[t];
                const Vec3d& p0t = mMesh.points[tri[0]];
                const Vec3d nT = triangleNormal(mMesh, t);
                const double na = dot(nT, c.uPart), nb = dot(nT, c.vPart), nw = dot(nT, c.normalPart);
                const double a0 = dot(p0t, c.uPart), b0 = dot(p0t, c.vPart), w0 = dot(p0t, c.normalPart);
                // The surface's derivatives along the chart's u and v (mm per mm): the axis
                // directions lifted onto the triangle's plane.
                const Vec3d dPda = c.uPart + c.normalPart * (-na / nw), dPdb = c.vPart + c.normalPart * (-nb / nw);
                Footprint fp;
                fp.halfAxis[0] = mPlacement.dirToLog(dPda) * (0.5 * mStepMm);
                fp.halfAxis[1] = mPlacement.dirToLog(-dPdb) * (0.5 * mStepMm);  // slice's "up" is −v
                for (int sy = 0; sy < k; ++sy)
                    for (int sx = 0; sx < k; ++sx) {
                        const double a = c.uMinMm + ((x - c.x0Px) + (sx + 0.5) / k) / mAtlas.texelsPerMm;
                        const double b = c.vMinMm + ((y - c.y0Px) + (sy + 0.5) / k) / mAtlas.texelsPerMm;
                        const double w = w0 - (na * (a - a0) + nb * (b - b0)) / nw;
                        const Vec3d pPart = c.uPart * a + c.vPart * b + c.normalPart * w;
                        const size_t si = sampleIndex(task.alongV, j, ti, sx, sy);
                        mPoints[si] = mPlacement.toLog(pPart);
                        mFootprints[si] = fp;
                    }
            }
    }

    /// The field's values at the chunk's n samples, bound to the mean.
    void sampleField(size_t n) {
        mColorV.resize(3 * n);
        mFiberV.resize(3 * n);
        mIn.resize(n);
        FieldOutputs out;
        out.inside = mIn.data();
        out.add(mColor, mColorV.data());
        out.add(mFiber, mFiberV.data());
        if (mHaveVessels) {
            mVesselV.resize(n);
            out.add(mVessel, mVesselV.data());
        }
        if (mHaveRays) {
            mRayV.resize(n);
            out.add(mRay, mRayV.data());
        }
        mField.sample(mPoints.data(), mFootprints.data(), n, out);
        mBound.assign({mColorV.data(), mFiberV.data()});
        if (mHaveVessels) mBound.push_back(mVesselV.data());
        if (mHaveRays) mBound.push_back(mRayV.data());
        mMean.bind(mBound, mFiberV.data());
    }

    /// Each texel's values, into the image; the tangent frame is the triangle's, kept while it
    /// lasts. Returns the texels written.
    uint64_t writeTexels(const TexelTask& task, const UvChart& c) {
        const int k = mK;
        float* const* planeOf = mPlanes;
        uint64_t covered = 0;
        int32_t frameOf = -1;
        Vec3d n3, T, B, nLog, tLog, bLog;
        for (int j = 0; j < task.span; ++j)
            for (size_t ti = 0; ti < mCount[j]; ++ti) {
                int x, y;
                texelOf(task, j, ti, x, y);
                ++covered;
                const size_t pix = static_cast<size_t>(y) * mAtlas.widthPx + x;
                // Tangent space of the texel's triangle: T along +u, B along +v, both in the surface.
                const int32_t t = mAtlas.texelTriangle[pix];
                if (t != frameOf) {
                    frameOf = t;
                    n3 = normalize(triangleNormal(mMesh, static_cast<uint32_t>(t)));
                    Vec3d dPda, dPdb;
                    if (mAtlas.ownUvs) {
                        dPda = mAtlas.texelFrame[t][1], dPdb = mAtlas.texelFrame[t][2];
                    } else {
                        const double na = dot(n3, c.uPart), nb = dot(n3, c.vPart), nw = dot(n3, c.normalPart);
                        dPda = c.uPart + c.normalPart * (-na / nw), dPdb = c.vPart + c.normalPart * (-nb / nw);
                    }
                    T = normalize(dPda - n3 * dot(dPda, n3));
                    B = dPdb - n3 * dot(dPdb, n3);
                    B = normalize(B - T * dot(B, T));
                    nLog = mPlacement.dirToLog(n3), tLog = mPlacement.dirToLog(T), bLog = mPlacement.dirToLog(B);
                }
                // As slice() averages a pixel: sub-rows, then along them; the samples inside the log.
                mMean.begin(nLog, tLog, bLog);
                for (int sy = 0; sy < k; ++sy)
                    for (int sx = 0; sx < k; ++sx) {
                        const size_t si = sampleIndex(task.alongV, j, ti, sx, sy);
                        if (mIn[si]) mMean.add(si);
                    }
                const int m = mMean.count();
                planeOf[kInside][pix] = static_cast<float>(static_cast<double>(m) / (k * k));
                if (m == 0) continue;
                for (int q = 0; q < 3; ++q) planeOf[kR + q][pix] = static_cast<float>(mMean.mean(0, q));
                if (mHaveVessels) planeOf[kVessel][pix] = static_cast<float>(mMean.mean(2, 0));
                if (mHaveRays) planeOf[kRay][pix] = static_cast<float>(mMean.mean(mHaveVessels ? 3 : 2, 0));
                planeOf[kDive][pix] = static_cast<float>(mMean.dive());
                const Vec3d fPart = mPlacement.dirToPart(mMean.direction(1));
                for (int q = 0; q < 3; ++q) planeOf[kFx + q][pix] = static_cast<float>(fPart[q]);
                const Vec3d inPlane = fPart - n3 * dot(fPart, n3);
                const double len = length(inPlane);
                planeOf[kStrength][pix] = static_cast<float>(len);
                const double u = dot(inPlane, T), v = dot(inPlane, B), l2 = std::sqrt(u * u + v * v);
                if (len > 0 && l2 > 0) {
                    planeOf[kAu][pix] = static_cast<float>(u / l2);
                    planeOf[kAv][pix] = static_cast<float>(v / l2);
                }
            }
        return covered;
    }

    const WoodField& mField;
    const TriangleMesh& mMesh;
    const Placement& mPlacement;
    const UvAtlas& mAtlas;
    const int mK;
    float* const* mPlanes;
    const Attribute &mColor, &mFiber, &mVessel, &mRay;
    const bool mHaveVessels, mHaveRays;
    SampleMean mMean;
    const double mStepMm;
    std::vector<int> mXs[kBand];  // per line of the task: its covered texels' positions along it
    size_t mFirst[kBand] = {}, mCount[kBand] = {}, mBase[kBand] = {};  // the chunk's texels of each line
    std::vector<Vec3d> mPoints;
    std::vector<Footprint> mFootprints;
    std::vector<float> mColorV, mFiberV, mVesselV, mRayV;
    std::vector<uint8_t> mIn;
    std::vector<const float*> mBound;
};

/// Dilation, chart by chart within its padded rectangle (rectangles never meet): ring r gives
/// each empty texel the value of its first neighbour filled before ring r (edge neighbours
/// first, then corners, in a fixed order) — the value of a nearest covered texel.
void dilate(const UvAtlas& atlas, ImageF& img) {
    const int W = atlas.widthPx, H = atlas.heightPx;
    // The ring a texel was filled in (0: covered), kNotYet until then.
    constexpr uint8_t kNotYet = 255;
    std::vector<uint8_t> filled(static_cast<size_t>(W) * H);
    for (size_t i = 0; i < filled.size(); ++i) filled[i] = atlas.texelChart[i] >= 0 ? 0 : kNotYet;
    static const int kNeighbours[8][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
    std::vector<float*> planes;
    for (const auto& named : img.planes()) planes.push_back(img.find(named.first));
    std::vector<size_t> empty;  // a chart's texels not yet filled, row by row
    for (const UvChart& c : atlas.charts) {
        const int xLo = std::max(0, c.x0Px - atlas.paddingPx), xHi = std::min(W, c.x0Px + c.widthPx + atlas.paddingPx);
        const int yLo = std::max(0, c.y0Px - atlas.paddingPx), yHi = std::min(H, c.y0Px + c.heightPx + atlas.paddingPx);
        empty.clear();
        for (int y = yLo; y < yHi && atlas.paddingPx > 0; ++y)
            for (int x = xLo; x < xHi; ++x)
                if (filled[static_cast<size_t>(y) * W + x] == kNotYet) empty.push_back(static_cast<size_t>(y) * W + x);
        for (int ring = 1; ring <= atlas.paddingPx && !empty.empty(); ++ring) {
            size_t kept = 0;
            for (const size_t i : empty) {
                const int x = static_cast<int>(i % W), y = static_cast<int>(i / W);
                for (const auto& d : kNeighbours) {
                    const int nx = x + d[0], ny = y + d[1];
                    if (nx < xLo || nx >= xHi || ny < yLo || ny >= yHi) continue;
                    const size_t j = static_cast<size_t>(ny) * W + nx;
                    if (filled[j] >= ring) continue;  // kNotYet too
                    for (float* plane : planes) plane[i] = plane[j];
                    filled[i] = static_cast<uint8_t>(ring);
                    break;
                }
                if (filled[i] == kNotYet) empty[kept++] = i;
            }
            empty.resize(kept);
        }
    }
}

}  // namespace

SurfaceTextures bakeTextures(const WoodField& field, const TriangleMesh& mesh, const Placement& placement,
                             const UvAtlas& atlas, const TextureOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    const int k = static_cast<int>(std::lround(std::sqrt(static_cast<double>(o.spp))));
    if (o.spp < 1 || k * k != o.spp || k > 16)
        throw InputError::forParameter("TextureOptions::spp",
                                      "expected a square number of samples per texel (1, 4, 9, 16, … 256), got " +
                                          std::to_string(o.spp));
    SurfaceTextures result;
    result.image = ImageF(atlas.widthPx, atlas.heightPx);
    float* planes[kPlanes];
    for (int q = 0; q < kPlanes; ++q) planes[q] = result.image.add(kPlaneNames[q]);
    const std::vector<TexelTask> tasks = texelTasks(atlas, placement);
    std::atomic<uint64_t> covered{0};
    tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, tasks.size()), [&](const tbb::blocked_range<size_t>& range) {
            TexelBaker baker(field, mesh, placement, atlas, k, planes);
            uint64_t here = 0;
            for (size_t r = range.begin(); r != range.end(); ++r) here += baker.run(tasks[r]);
            covered += here;
        });
    });
    result.coveredTexels = covered.load();
    result.samples = result.coveredTexels * static_cast<uint64_t>(o.spp);
    dilate(atlas, result.image);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

void writeTexturePng(const std::string& path, const SurfaceTextures& textures) {
    const ImageF& img = textures.image;
    writePng(path, img.width(), img.height(),
             toSrgb8(img.find("color.R"), img.find("color.G"), img.find("color.B"), img.width(), img.height()).data());
}

}  // namespace xylo
