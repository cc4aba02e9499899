// Surface texture speed: the texels of a cut part's surface against `xylo slice`'s pixels at the
// same footprint, in the same run.
//
//   texture_speed [CONFIG [REPEATS [TEXELS_PER_MM [SPP [leg]]]]]
//
// The part: a 40 × 160 × 40 mm leg (a box, so that each face is exactly a slice's plane), placed
// 40 mm from the pith with a general rotation (no face along the log's axes: the texture's
// points share no column), at TEXELS_PER_MM (default 4) with SPP samples (default: 1, then 4, the
// cut's), one thread.
// The slices: the six faces' planes, the same pixel size, spp and channels (colour, fibre,
// vessel, ray where the config has them), one thread. Each repeat times both (alternating which
// goes first); reported: texels per second, pixels per second, and the median of the per-repeat
// ratios of cost per texel to cost per pixel. Also a cylinder of 20,000 triangles (curved
// charts) for its rate alone (not with `leg`). Default CONFIG: configs/default.toml, every effect on.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "xylo/config/attributes.h"
#include "xylo/config/load.h"
#include "xylo/cut/part_bake.h"
#include "xylo/cut/placement.h"
#include "xylo/mesh/shapes.h"
#include "xylo/texture/surface_texture.h"
#include "xylo/field/wood_field.h"
#include "xylo/slice/slice.h"
#include "xylo/slice/source.h"

namespace {

using namespace xylo;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

MeshPart partOf(const std::string& name, TriangleMesh mesh) {
    MeshPart p;
    p.name = name;
    p.mesh = std::move(mesh);
    p.volumeMm3 = signedVolume(p.mesh);
    return p;
}

}  // namespace

int main(int argc, char** argv) {
    ConfigSources src;
    src.path = argc > 1 && argv[1][0] ? argv[1] : XYLO_SOURCE_DIR "/configs/default.toml";
    const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
    const double texelsPerMm = argc > 3 ? std::atof(argv[3]) : 4;
    std::vector<int> spps = {1, 4};
    if (argc > 4) spps = {std::max(1, std::atoi(argv[4]))};
    const LogConfig config = loadConfig(src).config;
    const WoodField logField(config);

    const TriangleMesh leg = shapes::box({-20, -80, -20}, {20, 80, 20});
    PlacementRequest q;
    q.place = std::array<double, 6>{40, 100, 0, 3, 7, 25};
    const PlacedPart placed = placeParts(logField, {partOf("leg", leg)}, {q}, PackOptions{}).at(0);
    const Placement& pl = placed.placement;
    const UvAtlas atlas = makeAtlas(leg, texelsPerMm, 16384, 4);
    const BoxMm box = logBoxOf(placed);
    const Vec3d pad{2, 2, 2};
    const WoodField field(config, BoxMm{box.lo - pad, box.hi + pad}, 0.5 / texelsPerMm);
    TextureOptions to;
    to.threads = 1;

    for (const int spp : spps) {
        to.spp = spp;
        // The slices of the six faces' planes (surface_texture.h: right u, up −v, normal n).
        std::vector<SliceOptions> faces;
        std::vector<SliceChannel> channels = {SliceChannel::of(attribute("color")), SliceChannel::of(attribute("fiber"))};
        for (const char* name : {"vessel", "ray"})
            if (attribute(name).availableIn(config)) channels.push_back(SliceChannel::of(attribute(name)));
        uint64_t pixels = 0;
        for (const UvChart& c : atlas.charts) {
            const double w = dot(leg.points[leg.triangles[c.triangles[0]][0]], c.normalPart);
            const Vec3d centre = c.uPart * (c.uMinMm + 0.5 * c.widthPx / texelsPerMm) +
                                 c.vPart * (c.vMinMm + 0.5 * c.heightPx / texelsPerMm) + c.normalPart * w;
            SliceOptions so;
            so.plane.origin = pl.toLog(centre);
            so.plane.normal = pl.dirToLog(c.normalPart);
            so.plane.up = pl.dirToLog(-c.vPart);
            so.plane.right = pl.dirToLog(c.uPart);
            so.plane.widthPx = c.widthPx;
            so.plane.heightPx = c.heightPx;
            so.plane.pixelMm = 1 / texelsPerMm;
            so.spp = to.spp;
            so.threads = 1;
            so.channels = channels;
            faces.push_back(so);
            pixels += static_cast<uint64_t>(c.widthPx) * c.heightPx;
        }
        const auto source = configSource(config, "bench", BoxMm{box.lo - pad, box.hi + pad}, 0.5 / texelsPerMm);

        std::printf("texture_speed: %s, leg 40 x 160 x 40 mm at %g texels/mm, spp %d, one thread; atlas %d x %d\n",
                    src.path.c_str(), texelsPerMm, to.spp, atlas.widthPx, atlas.heightPx);
        std::vector<double> ratios, texelRates, pixelRates;
        uint64_t texels = 0;
        for (int r = 0; r < repeats; ++r) {
            double texSeconds = 0, sliceSeconds = 0;
            auto runTexture = [&] {
                const SurfaceTextures t = bakeTextures(field, leg, pl, atlas, to);
                texSeconds = t.seconds;
                texels = t.coveredTexels;
            };
            auto runSlices = [&] {
                const auto start = std::chrono::steady_clock::now();
                for (const SliceOptions& so : faces) slice(*source, so);
                sliceSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            };
            if (r % 2) runSlices(), runTexture();
            else runTexture(), runSlices();
            const double perTexel = texSeconds / texels, perPixel = sliceSeconds / pixels;
            texelRates.push_back(1 / perTexel);
            pixelRates.push_back(1 / perPixel);
            ratios.push_back(perTexel / perPixel);
            std::printf("  repeat %d: %llu texels in %.3f s (%.3g texels/s), %llu pixels in %.3f s (%.3g pixels/s): ratio %.3f\n",
                        r + 1, static_cast<unsigned long long>(texels), texSeconds, 1 / perTexel,
                        static_cast<unsigned long long>(pixels), sliceSeconds, 1 / perPixel, perTexel / perPixel);
        }
        std::printf("median, spp %d: %.3g texels/s per core, %.3g pixels/s; cost per texel / per pixel %.3f (target <= 1.5)\n",
                    to.spp, median(texelRates), median(pixelRates), median(ratios));
    }

    if (argc > 5 && std::string(argv[5]) == "leg") return 0;
    // A curved part: a cylinder's many narrow charts.
    const TriangleMesh round = shapes::cylinder({0, -80, 0}, 20, 160, 5000);
    const PlacedPart placedRound = placeParts(logField, {partOf("round", round)}, {q}, PackOptions{}).at(0);
    const UvAtlas roundAtlas = makeAtlas(round, texelsPerMm, 16384, 4);
    const BoxMm roundBox = logBoxOf(placedRound);
    const WoodField roundField(config, BoxMm{roundBox.lo - pad, roundBox.hi + pad}, 0.5 / texelsPerMm);
    to.spp = spps.back();
    const SurfaceTextures t = bakeTextures(roundField, round, placedRound.placement, roundAtlas, to);
    std::printf("cylinder, %zu triangles, %zu charts, spp %d: %llu texels in %.3f s, %.3g texels/s per core\n",
                round.triangles.size(), roundAtlas.charts.size(), to.spp, static_cast<unsigned long long>(t.coveredTexels),
                t.seconds, t.coveredTexels / t.seconds);
    return 0;
}
