// Slicing: a plane of the log sampled into image channels (data and shaded colour), each pixel
// the average of spp samples on a regular sub-grid of its footprint.
#pragma once

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "xylo/core/progress.h"
#include "xylo/image/image.h"
#include "xylo/shade/marschner.h"
#include "xylo/image/plane.h"
#include "xylo/slice/source.h"

namespace xylo {

enum class ShadingModel { Phong, Marschner };
const char* shadingModelName(ShadingModel m);  ///< "phong", "marschner"
std::optional<ShadingModel> shadingModelFromName(const std::string& name);

struct ShadingOptions {
    ShadingModel model = ShadingModel::Phong;
    /// Phong (eq. 4 in 3D): fig. 9's 30 % specular; the shininess is xylo's choice.
    double kd = 0.7, ks = 0.3, shininess = 20;
    /// Marschner et al. 2005: the fibre highlight is coloured by the wood's albedo (it passes
    /// through the wood beneath the finish); the finish's own reflection is white.
    MarschnerParams marschner;
    std::optional<Vec3d> view;                  ///< toward the eye; default the face's normal
    bool greyAlbedo = false;                    ///< shade the reflectance (the paper's grey) instead of the colour
};

/// A channel group of a slice: the shaded colour, one of the field's attributes, or what the
/// fibre direction shows in the face. EXR channels:
///  - shaded: R, G, B, A, the colour premultiplied by A = the fraction of the pixel inside the log;
///  - an attribute: its channels (attributes.h), "density.V", "color.R", …, "fiber.X", …;
///  - dive: dive.V, the fibre's dive angle α in radians;
///  - flow: flow.U, flow.V, the fibre projected into the image (U right, V up).
struct SliceChannel {
    enum class Kind { Shaded, Attribute, Dive, Flow };
    Kind kind = Kind::Shaded;
    const Attribute* attribute = nullptr;  ///< the row, for Kind::Attribute

    static SliceChannel shaded() { return {Kind::Shaded, nullptr}; }
    static SliceChannel of(const Attribute& a) { return {Kind::Attribute, &a}; }
    static SliceChannel dive() { return {Kind::Dive, nullptr}; }
    static SliceChannel flow() { return {Kind::Flow, nullptr}; }
    /// "shaded", the attribute's name, "dive" or "flow".
    std::string name() const;
    /// Its EXR channels.
    std::vector<std::string> planes() const;
    bool operator==(const SliceChannel& o) const { return kind == o.kind && attribute == o.attribute; }
};
/// Every channel group, in order: shaded, the table's attributes, dive, flow.
std::vector<SliceChannel> sliceChannels();
/// The group of that name (as name() gives it), or nullopt.
std::optional<SliceChannel> sliceChannelFromName(const std::string& name);
/// "shaded, density, …, flow" for messages.
std::string sliceChannelNames();

struct SliceOptions {
    SlicePlane plane;
    int spp = 4;                    ///< samples per pixel: 1, 4, 9, 16, … (a k × k sub-grid)
    std::vector<SliceChannel> channels;  ///< empty: every channel group of sliceChannels() the source can give
    std::vector<Vec3d> lights;      ///< toward the light, log frame; [0] shades R, G, B
    ShadingOptions shading;
    int threads = 0;
    Reporter* reporter = nullptr;  ///< told how far the slice is, asked whether to stop (may be null)
};

struct SliceResult {
    ImageF image;                             ///< every requested channel
    std::vector<std::vector<float>> frames;   ///< interleaved linear RGB (premultiplied) for lights[1..]
    uint64_t samples = 0, insidePixels = 0;
    double seconds = 0;
};

/// The channel groups a slice of `source` with `options` makes, in order: the asked ones, or every
/// one of sliceChannels() the source can give. InputError for an asked one the source cannot give.
/// (What slice() makes: a command checks its outputs against it before it writes anything.)
std::vector<SliceChannel> sliceChannelGroups(const SliceSource& source, const SliceOptions& options);

/// Samples the plane. Data channels average the samples inside the log (a pixel wholly outside
/// holds 0); the fibre is the normalised mean direction; dive and flow are means of the
/// samples' values. Throws InputError for a bad spp, a channel the source cannot give, or a
/// plane that misses the log.
SliceResult slice(const SliceSource& source, const SliceOptions& options);

/// The EXR header of a slice: the plane (origin, normal, up, right, size, pixel size), the
/// face, the tree axis in image axes, the source, the shading and the resolved config.
ImageAttributes sliceAttributes(const SliceSource& source, const SliceOptions& options);

/// The light of incidence δ (degrees) in the plane of the face's normal and up direction.
Vec3d lightAtIncidenceDeg(const SlicePlane& plane, double deltaDeg);

/// A light sweep: `steps` lights of incidence fromDeg … toDeg, evenly spaced (steps >= 2).
std::vector<Vec3d> sweepLights(const SlicePlane& plane, double fromDeg, double toDeg, int steps);

/// The shaded colour (R, G, B) as an 8-bit sRGB PNG; InputError if the slice has no shaded channel.
void writeSlicePng(const std::string& path, const SliceResult& result);
/// The light sweep's frames (SliceResult::frames, lights[1..]) as STEM-000.png, STEM-001.png, …
/// and the animated STEM.gif, `delay` hundredths of a second a frame, looping.
void writeSweep(const std::string& stem, const SliceResult& result, int delay);
/// A line-integral-convolution picture of the fibre flow (grey PNG, streamlines `halfLengthPx`
/// pixels either way); InputError if the slice has no flow channel.
void writeFlowPicture(const std::string& path, const SliceResult& result, int halfLengthPx);
/// The slice's statistics as JSON: width_px, height_px, spp, samples, inside_pixels, slice_seconds.
void writeSliceReport(const std::string& path, const SliceResult& result, const SliceOptions& options);

}  // namespace xylo
