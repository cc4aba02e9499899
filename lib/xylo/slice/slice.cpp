// The slicing loop: row blocks in parallel, k × k samples per pixel, shading per sample.
#include "xylo/slice/slice.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/progress.h"
#include "xylo/image/gif.h"
#include "xylo/image/lic.h"
#include "xylo/image/png.h"
#include "xylo/field/sample_mean.h"
#include "xylo/shade/shading.h"

namespace xylo {

const char* shadingModelName(ShadingModel m) { return m == ShadingModel::Marschner ? "marschner" : "phong"; }

std::optional<ShadingModel> shadingModelFromName(const std::string& name) {
    for (ShadingModel m : {ShadingModel::Phong, ShadingModel::Marschner})
        if (name == shadingModelName(m)) return m;
    return std::nullopt;
}

namespace {

constexpr int kRowsPerTask = 4;

/// The attributes a channel group needs from a source.
std::vector<const Attribute*> needs(const SliceChannel& c, bool grey) {
    switch (c.kind) {
        case SliceChannel::Kind::Shaded: return {&attribute("fiber"), &attribute(grey ? "reflectance" : "color")};
        case SliceChannel::Kind::Attribute: return {c.attribute};
        case SliceChannel::Kind::Dive:
        case SliceChannel::Kind::Flow: return {&attribute("fiber")};
    }
    return {};
}

}  // namespace

std::string SliceChannel::name() const {
    switch (kind) {
        case Kind::Shaded: return "shaded";
        case Kind::Attribute: return attribute->name;
        case Kind::Dive: return "dive";
        case Kind::Flow: return "flow";
    }
    return "?";
}

std::vector<std::string> SliceChannel::planes() const {
    switch (kind) {
        case Kind::Shaded: return {"R", "G", "B", "A"};
        case Kind::Attribute: {
            std::vector<std::string> out;
            for (int c = 0; c < attribute->components(); ++c) out.push_back(attribute->channel(c));
            return out;
        }
        case Kind::Dive: return {"dive.V"};
        case Kind::Flow: return {"flow.U", "flow.V"};
    }
    return {};
}

std::vector<SliceChannel> sliceChannels() {
    std::vector<SliceChannel> all = {SliceChannel::shaded()};
    for (const Attribute& a : attributeTable()) all.push_back(SliceChannel::of(a));
    all.push_back(SliceChannel::dive());
    all.push_back(SliceChannel::flow());
    return all;
}

std::optional<SliceChannel> sliceChannelFromName(const std::string& name) {
    for (const SliceChannel& c : sliceChannels())
        if (c.name() == name) return c;
    return std::nullopt;
}

std::string sliceChannelNames() {
    std::string all;
    for (const SliceChannel& c : sliceChannels()) all += (all.empty() ? "" : ", ") + c.name();
    return all;
}

Vec3d lightAtIncidenceDeg(const SlicePlane& plane, double deltaDeg) {
    return lightAtIncidence(plane.normal, plane.up, deltaDeg * kPi / 180.0);
}

std::vector<Vec3d> sweepLights(const SlicePlane& plane, double fromDeg, double toDeg, int steps) {
    std::vector<Vec3d> lights;
    for (int i = 0; i < steps; ++i) lights.push_back(lightAtIncidenceDeg(plane, fromDeg + (toDeg - fromDeg) * i / (steps - 1)));
    return lights;
}

void writeSlicePng(const std::string& path, const SliceResult& r) {
    const ImageF& img = r.image;
    if (!img.find("R")) throw InputError::forParameter("writeSlicePng", "needs the shaded channel");
    writePng(path, img.width(), img.height(),
             toSrgb8(img.find("R"), img.find("G"), img.find("B"), img.width(), img.height()).data());
}

void writeSweep(const std::string& stem, const SliceResult& r, int delay) {
    const ImageF& img = r.image;
    const int w = img.width(), h = img.height();
    std::vector<std::vector<uint8_t>> frames;
    std::vector<float> planes(3 * img.pixels());
    for (size_t f = 0; f < r.frames.size(); ++f) {
        for (size_t i = 0; i < img.pixels(); ++i)
            for (int q = 0; q < 3; ++q) planes[q * img.pixels() + i] = r.frames[f][3 * i + q];
        frames.push_back(toSrgb8(&planes[0], &planes[img.pixels()], &planes[2 * img.pixels()], w, h));
        char name[32];
        std::snprintf(name, sizeof name, "-%03zu.png", f);
        writePng(stem + name, w, h, frames.back().data());
    }
    writeGif(stem + ".gif", w, h, frames, delay, true);
}

void writeFlowPicture(const std::string& path, const SliceResult& r, int halfLengthPx) {
    const ImageF& img = r.image;
    if (!img.find("flow.U")) throw InputError::forParameter("writeFlowPicture", "needs the flow channel (the fiber grid)");
    const std::vector<float> grey =
        lineIntegralConvolution(img.find("flow.U"), img.find("flow.V"), img.width(), img.height(), halfLengthPx, 1);
    std::vector<uint8_t> rgb(3 * img.pixels());
    for (size_t i = 0; i < img.pixels(); ++i)
        rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = static_cast<uint8_t>(std::lround(255 * grey[i]));
    writePng(path, img.width(), img.height(), rgb.data());
}

void writeSliceReport(const std::string& path, const SliceResult& r, const SliceOptions& o) {
    char text[320];
    std::snprintf(text, sizeof text,
                  "{\"width_px\": %d, \"height_px\": %d, \"spp\": %d, \"samples\": %llu, \"inside_pixels\": %llu, "
                  "\"slice_seconds\": %.6f}\n",
                  r.image.width(), r.image.height(), o.spp, static_cast<unsigned long long>(r.samples),
                  static_cast<unsigned long long>(r.insidePixels), r.seconds);
    writeFileAtomic(path, text);
}

std::vector<SliceChannel> sliceChannelGroups(const SliceSource& source, const SliceOptions& o) {
    const bool grey = o.shading.greyAlbedo;
    // The asked ones (each must be available), or all available; in the order of sliceChannels()
    // (then of the asked list, for attributes outside the table).
    std::vector<SliceChannel> groups;
    auto wanted = [&](const SliceChannel& c) { return std::find(groups.begin(), groups.end(), c) != groups.end(); };
    if (o.channels.empty()) {
        for (const SliceChannel& c : sliceChannels()) {
            bool ok = true;
            for (const Attribute* a : needs(c, grey)) ok = ok && source.has(*a);
            if (ok) groups.push_back(c);
        }
        return groups;
    }
    for (const SliceChannel& c : o.channels) {
        for (const Attribute* a : needs(c, grey))
            if (!source.has(*a))
                throw InputError(source.description() + ": channel \"" + c.name() + "\" needs the \"" + a->name +
                                 "\" grid, which the source does not have");
    }
    for (const SliceChannel& c : sliceChannels())
        if (std::find(o.channels.begin(), o.channels.end(), c) != o.channels.end()) groups.push_back(c);
    for (const SliceChannel& c : o.channels)
        if (!wanted(c)) groups.push_back(c);
    return groups;
}

namespace {

/// What a slice evaluates and where its channels go: the source's attributes (the groups', and
/// what shading, dive and flow need), each attribute group's planes with its slot among them,
/// the shaded, dive and flow planes.
struct SliceLayout {
    struct DataGroup {
        const Attribute* attribute;
        int slot;
        std::vector<float*> planes;
    };
    std::vector<const Attribute*> evaluated;
    std::vector<DataGroup> data;
    std::vector<float*> shadedPlanes, divePlanes, flowPlanes;
    int fiberSlot = -1, albedoSlot = -1;  // -1: not evaluated
    bool shade = false;

    SliceLayout(const std::vector<SliceChannel>& groups, bool grey, ImageF& img) {
        auto wanted = [&](const SliceChannel& c) { return std::find(groups.begin(), groups.end(), c) != groups.end(); };
        shade = wanted(SliceChannel::shaded());
        const Attribute& fiberAttr = attribute("fiber");
        const Attribute& albedoAttr = attribute(grey ? "reflectance" : "color");
        const bool anyFiber = shade || wanted(SliceChannel::of(fiberAttr)) || wanted(SliceChannel::dive()) ||
                              wanted(SliceChannel::flow());
        for (const SliceChannel& c : groups)
            for (const Attribute* a : needs(c, grey))
                if (std::find(evaluated.begin(), evaluated.end(), a) == evaluated.end()) evaluated.push_back(a);
        auto slot = [&](const Attribute& a) {
            return static_cast<int>(std::find(evaluated.begin(), evaluated.end(), &a) - evaluated.begin());
        };
        fiberSlot = anyFiber ? slot(fiberAttr) : -1;
        albedoSlot = shade ? slot(albedoAttr) : -1;
        for (const SliceChannel& c : groups) {
            std::vector<float*> planes;
            for (const std::string& name : c.planes()) planes.push_back(img.add(name));
            switch (c.kind) {
                case SliceChannel::Kind::Shaded: shadedPlanes = planes; break;
                case SliceChannel::Kind::Dive: divePlanes = planes; break;
                case SliceChannel::Kind::Flow: flowPlanes = planes; break;
                case SliceChannel::Kind::Attribute: data.push_back({c.attribute, slot(*c.attribute), planes}); break;
            }
        }
    }

    std::vector<const Attribute*> averaged() const {
        std::vector<const Attribute*> a;
        for (const DataGroup& g : data) a.push_back(g.attribute);
        return a;
    }
};

/// One thread's slicing of row tasks: the k × k sub-grid of kRowsPerTask rows of pixels as one
/// lattice of the source, each pixel's mean (SampleMean) and its shading under every light.
class RowSlicer {
public:
    RowSlicer(const SliceSource& source, const SliceOptions& o, const SliceLayout& layout, int k, SliceResult& result)
        : mSource(source), mO(o), mPlane(o.plane), mLayout(layout), mK(k), mResult(result),
          mMean(layout.averaged()), mBound(layout.data.size()),
          mExtraLights(o.lights.size() > 1 ? o.lights.size() - 1 : 0), mExtra(3 * mExtraLights),
          mView(normalize(o.shading.view.value_or(o.plane.normal))), mValues(layout.evaluated.size()) {}

    /// Slices rows [4·task, 4·task + 4) of the image; returns its pixels inside the log.
    uint64_t run(int task) {
        const int r0 = task * kRowsPerTask, r1 = std::min(mPlane.heightPx, r0 + kRowsPerTask);
        sampleRows(r0, r1);
        uint64_t inside = 0;
        for (int row = r0; row < r1; ++row)
            for (int col = 0; col < mPlane.widthPx; ++col) inside += pixel(r0, row, col);
        return inside;
    }

private:
    /// The source's values at the sub-grid of rows [r0, r1), bound to the mean.
    void sampleRows(int r0, int r1) {
        const int k = mK, cols = mPlane.widthPx * k, rows = (r1 - r0) * k;
        const size_t n = static_cast<size_t>(cols) * rows;
        mIn.resize(n);
        FieldOutputs out;
        out.inside = mIn.data();
        for (size_t j = 0; j < mLayout.evaluated.size(); ++j) {
            mValues[j].resize(n * mLayout.evaluated[j]->components());
            out.add(*mLayout.evaluated[j], mValues[j].data());
        }
        mFiber = mLayout.fiberSlot >= 0 ? mValues[mLayout.fiberSlot].data() : nullptr;
        mAlbedo = mLayout.albedoSlot >= 0 ? mValues[mLayout.albedoSlot].data() : nullptr;
        for (size_t g = 0; g < mLayout.data.size(); ++g) mBound[g] = mValues[mLayout.data[g].slot].data();
        mMean.bind(mBound, mFiber);
        const double step = mPlane.pixelMm / k;
        // Each sample's footprint: its cell of the sub-grid (vessel and ray occupancy average it).
        Footprint fp;
        fp.halfAxis[0] = mPlane.right * (0.5 * step);
        fp.halfAxis[1] = mPlane.up * (0.5 * step);
        Lattice lat;
        lat.origin = mPlane.at(0.5 / k, r0 + 0.5 / k);
        lat.step[0] = mPlane.right * step;
        lat.step[1] = mPlane.up * (-step);
        lat.step[2] = mPlane.normal;
        lat.count[0] = cols;
        lat.count[1] = rows;
        lat.count[2] = 1;
        lat.stride[0] = 1;
        lat.stride[1] = cols;
        lat.stride[2] = 0;
        mSource.sample(lat, fp, out);
    }

    /// Sample s's colour under each light: the first's added to shaded, the others' to mExtra.
    void shadeSample(size_t s, double shaded[3]) {
        const ShadingOptions& sh = mO.shading;
        const Vec3d d{mFiber[3 * s], mFiber[3 * s + 1], mFiber[3 * s + 2]};
        double albedo[3];
        for (int q = 0; q < 3; ++q) albedo[q] = sh.greyAlbedo ? mAlbedo[s] : mAlbedo[3 * s + q];
        for (size_t li = 0; li < mO.lights.size(); ++li) {
            double diffuse, colored, white;  // × albedo, × albedo, × 1
            if (sh.model == ShadingModel::Phong) {
                const PhongTerms t = tiltedPhong(mPlane.normal, mPlane.up, d, mO.lights[li], mView, sh.shininess);
                diffuse = sh.kd * t.diffuse;
                colored = 0;
                white = sh.ks * t.specular;
            } else {
                const MarschnerTerms t = marschner(sh.marschner, mPlane.normal, d, mO.lights[li], mView);
                const double cosine = std::max(0.0, dot(mPlane.normal, mO.lights[li]));
                diffuse = cosine * t.diffuseFactor;
                colored = cosine * t.fiber;
                white = cosine * t.surface;
            }
            for (int q = 0; q < 3; ++q) {
                const double v = albedo[q] * (diffuse + colored) + white;
                if (li == 0) shaded[q] += v;
                else mExtra[3 * (li - 1) + q] += v;
            }
        }
    }

    /// Pixel (row, col) from its samples; 1 if any lies inside the log.
    int pixel(int r0, int row, int col) {
        const int k = mK, cols = mPlane.widthPx * k;
        const size_t pix = static_cast<size_t>(row) * mPlane.widthPx + col;
        mMean.begin(mPlane.normal, mPlane.right, mPlane.up);
        double shaded[3] = {0, 0, 0};
        std::fill(mExtra.begin(), mExtra.end(), 0.0);
        for (int sy = 0; sy < k; ++sy)
            for (int sx = 0; sx < k; ++sx) {
                const size_t s = static_cast<size_t>((row - r0) * k + sy) * cols + col * k + sx;
                if (!mIn[s]) continue;
                mMean.add(s);
                if (mLayout.shade) shadeSample(s, shaded);
            }
        const int m = mMean.count();
        if (m == 0) return 0;
        const double cover = static_cast<double>(m) / (k * k);
        // Data: the mean of the samples inside the log; a direction's mean renormalised.
        for (size_t g = 0; g < mLayout.data.size(); ++g) {
            const SliceLayout::DataGroup& group = mLayout.data[g];
            if (group.attribute->kind == AttributeKind::Direction) {
                const Vec3d d = mMean.direction(g);
                for (int q = 0; q < 3; ++q) group.planes[q][pix] = static_cast<float>(d[q]);
            } else {
                for (size_t q = 0; q < group.planes.size(); ++q)
                    group.planes[q][pix] = static_cast<float>(mMean.mean(g, static_cast<int>(q)));
            }
        }
        if (!mLayout.divePlanes.empty()) mLayout.divePlanes[0][pix] = static_cast<float>(mMean.dive());
        if (!mLayout.flowPlanes.empty()) {
            mLayout.flowPlanes[0][pix] = static_cast<float>(mMean.flowU());
            mLayout.flowPlanes[1][pix] = static_cast<float>(mMean.flowV());
        }
        // Shaded colour: premultiplied by the fraction of the pixel inside the log.
        const double w = 1.0 / (k * k);
        if (!mLayout.shadedPlanes.empty()) {
            for (int q = 0; q < 3; ++q) mLayout.shadedPlanes[q][pix] = static_cast<float>(shaded[q] * w);
            mLayout.shadedPlanes[3][pix] = static_cast<float>(cover);
        }
        for (size_t li = 0; li < mExtraLights; ++li)
            for (int q = 0; q < 3; ++q) mResult.frames[li][3 * pix + q] = static_cast<float>(mExtra[3 * li + q] * w);
        return 1;
    }

    const SliceSource& mSource;
    const SliceOptions& mO;
    const SlicePlane& mPlane;
    const SliceLayout& mLayout;
    const int mK;
    SliceResult& mResult;
    SampleMean mMean;
    std::vector<const float*> mBound;
    const size_t mExtraLights;
    std::vector<double> mExtra;
    const Vec3d mView;
    std::vector<std::vector<float>> mValues;  // per evaluated attribute
    std::vector<uint8_t> mIn;
    const float* mFiber = nullptr;
    const float* mAlbedo = nullptr;
};

}  // namespace

SliceResult slice(const SliceSource& source, const SliceOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    const SlicePlane& plane = o.plane;
    const int k = static_cast<int>(std::lround(std::sqrt(static_cast<double>(o.spp))));
    if (o.spp < 1 || k * k != o.spp || k > 16)
        throw InputError::forParameter("SliceOptions::spp",
                                      "expected a square number of samples per pixel (1, 4, 9, 16, … 256), got " +
                                          std::to_string(o.spp));
    const std::vector<SliceChannel> groups = sliceChannelGroups(source, o);
    SliceResult result;
    result.image = ImageF(plane.widthPx, plane.heightPx);
    const SliceLayout layout(groups, o.shading.greyAlbedo, result.image);
    if (layout.shade && o.lights.empty()) throw InputError("slice: shading needs a light");
    const size_t extraLights = o.lights.size() > 1 ? o.lights.size() - 1 : 0;
    result.frames.assign(extraLights, std::vector<float>(3 * result.image.pixels(), 0.0f));

    const BoxMm log = source.bounds();
    if (!intersects(plane, log))
        throw InputError("slice: the plane misses the log (which spans x, z in [" + std::to_string(log.lo.x) + ", " +
                         std::to_string(log.hi.x) + "] mm and y in [" + std::to_string(log.lo.y) + ", " +
                         std::to_string(log.hi.y) + "] mm)");
    const int tasks = (plane.heightPx + kRowsPerTask - 1) / kRowsPerTask;
    Stage progress(o.reporter, "slice", static_cast<uint64_t>(tasks));
    std::atomic<uint64_t> inside{0};
    tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, tasks), [&](const tbb::blocked_range<int>& range) {
            RowSlicer slicer(source, o, layout, k, result);
            for (int task = range.begin(); task != range.end(); ++task) {
                if (interrupted(o.reporter)) break;
                inside += slicer.run(task);
                progress.add();
            }
        });
    });
    progress.finish();
    throwIfInterrupted(o.reporter);
    result.insidePixels = inside.load();
    if (result.insidePixels == 0)
        throw InputError("slice: the plane misses the log: no pixel of the " + std::to_string(plane.widthPx) + " × " +
                         std::to_string(plane.heightPx) + " image lies inside it");
    result.samples = static_cast<uint64_t>(result.image.pixels()) * o.spp;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

ImageAttributes sliceAttributes(const SliceSource& source, const SliceOptions& o) {
    const SlicePlane& p = o.plane;
    ImageAttributes a;
    addPlaneAttributes(p, a);
    auto vec = [](const Vec3d& v) { return std::array<double, 3>{v.x, v.y, v.z}; };
    a.numbers.push_back({"xylo:spp", static_cast<double>(o.spp)});
    a.numbers.push_back({"xylo:shading:kd", o.shading.kd});
    a.numbers.push_back({"xylo:shading:ks", o.shading.ks});
    a.numbers.push_back({"xylo:shading:shininess", o.shading.shininess});
    if (!o.lights.empty()) a.vectors.push_back({"xylo:shading:light", vec(o.lights[0])});
    a.vectors.push_back({"xylo:shading:view", vec(normalize(o.shading.view.value_or(p.normal)))});
    a.strings.push_back({"xylo:version", XYLO_VERSION});
    a.strings.push_back({"xylo:source", source.description()});
    a.strings.push_back({"xylo:shading:model", shadingModelName(o.shading.model)});
    a.strings.push_back({"xylo:config", source.configToml()});
    return a;
}

}  // namespace xylo
