// The image module: EXR round trips and rejection, sRGB encoding, PNG and GIF files, and LIC.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <gif_lib.h>
#include <tbb/global_control.h>

#include "test_util.h"
#include "xylo/core/error.h"
#include "xylo/image/exr.h"
#include "xylo/image/gif.h"
#include "xylo/image/lic.h"
#include "xylo/image/png.h"

namespace xylo {
namespace {

namespace fs = std::filesystem;

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}
void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out << bytes;
}

/// Expects readExr(path) to throw InputError whose message names the file.
void expectExrRejected(const std::string& path) {
    try {
        readExr(path);
        ADD_FAILURE() << path << ": expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_LT(std::strlen(e.what()), 1000u);
    }
}

// --- EXR -------------------------------------------------------------------------------------

TEST(Exr, RoundTripChannelsValuesAndAttributes) {
    test::TempPath path("round.exr");
    const int w = 7, h = 5;
    ImageF image(w, h);
    // Insertion order deliberately not sorted.
    const std::vector<std::string> names = {"fiber.X", "R", "G", "B", "fiber.Z", "dive.V", "fiber.Y"};
    for (size_t c = 0; c < names.size(); ++c) {
        float* p = image.add(names[c]);
        for (int i = 0; i < w * h; ++i) p[i] = static_cast<float>(c) * 100.0f + i * 0.1f - 1.7f;
    }
    // Values no 16-bit format would keep.
    float* x = image.find("fiber.X");
    x[0] = 1e-30f;
    x[1] = -std::numeric_limits<float>::max();
    x[2] = std::numeric_limits<float>::denorm_min();
    x[3] = 0.1f;
    x[4] = -0.0f;

    ImageAttributes attrs;
    attrs.strings = {{"xylo:source", "oak.toml"}, {"xylo:config", "[rings]\nyears = 12\n"}};
    attrs.numbers = {{"xylo:plane:pixelMm", 0.05}, {"xylo:seed", 1234567890123.0}, {"xylo:pi", M_PI}};
    attrs.vectors = {{"xylo:plane:origin", {1.5, -2.25, 1e-9}}, {"xylo:plane:normal", {0, 0, 1}}};
    writeExr(path.path(), image, attrs);

    ImageAttributes back;
    const ImageF read = readExr(path.path(), &back);
    ASSERT_EQ(read.width(), w);
    ASSERT_EQ(read.height(), h);
    // OpenEXR's order: sorted by name.
    std::vector<std::string> sorted = names;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_EQ(read.planes().size(), names.size());
    for (size_t c = 0; c < sorted.size(); ++c) EXPECT_EQ(read.planes()[c].first, sorted[c]);
    for (const std::string& name : names) {
        const float* a = image.find(name);
        const float* b = read.find(name);
        ASSERT_NE(b, nullptr) << name;
        EXPECT_EQ(std::memcmp(a, b, sizeof(float) * w * h), 0) << name << ": not bit-identical";
    }

    auto findString = [&](const std::string& n) {
        for (const auto& [k, v] : back.strings)
            if (k == n) return v;
        return std::string("<missing>");
    };
    auto findNumber = [&](const std::string& n) {
        for (const auto& [k, v] : back.numbers)
            if (k == n) return v;
        return std::nan("");
    };
    auto findVector = [&](const std::string& n) {
        for (const auto& [k, v] : back.vectors)
            if (k == n) return v;
        return std::array<double, 3>{NAN, NAN, NAN};
    };
    EXPECT_EQ(findString("xylo:source"), "oak.toml");
    EXPECT_EQ(findString("xylo:config"), "[rings]\nyears = 12\n");
    EXPECT_EQ(findNumber("xylo:plane:pixelMm"), 0.05);
    EXPECT_EQ(findNumber("xylo:seed"), 1234567890123.0);
    EXPECT_EQ(findNumber("xylo:pi"), M_PI);
    EXPECT_EQ(findVector("xylo:plane:origin"), (std::array<double, 3>{1.5, -2.25, 1e-9}));
    EXPECT_EQ(findVector("xylo:plane:normal"), (std::array<double, 3>{0, 0, 1}));
    // Only ours: OpenEXR's own attributes are of other types.
    EXPECT_EQ(back.strings.size(), 2u);
    EXPECT_EQ(back.numbers.size(), 3u);
    EXPECT_EQ(back.vectors.size(), 2u);

    // A selection: just the channels named that the file has, the same bits.
    const std::vector<std::string> only = {"dive.V", "G", "no.such"};
    const ImageF some = readExr(path.path(), nullptr, &only);
    ASSERT_EQ(some.planes().size(), 2u);
    EXPECT_EQ(some.find("R"), nullptr);
    for (const char* name : {"dive.V", "G"}) {
        ASSERT_NE(some.find(name), nullptr) << name;
        EXPECT_EQ(std::memcmp(image.find(name), some.find(name), sizeof(float) * w * h), 0) << name;
    }
}

TEST(Exr, HalfChannelsReadAsFloat) {
    test::TempPath path("half.exr");
    const int w = 4, h = 2;
    Imf::Header header(w, h);
    header.channels().insert("Y", Imf::Channel(Imf::HALF));
    std::vector<half> data = {0.5f, 0.25f, -2.0f, 1024.0f, 0.0f, 1.0f, 3.0f, -0.125f};
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(data.data()), sizeof(half), sizeof(half) * w));
    {
        Imf::OutputFile out(path.path().c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(h);
    }
    const ImageF image = readExr(path.path());
    const float* y = image.find("Y");
    ASSERT_NE(y, nullptr);
    for (int i = 0; i < w * h; ++i) EXPECT_EQ(y[i], static_cast<float>(data[i])) << i;
}

TEST(Exr, RejectsMissingTextAndTruncatedFiles) {
    test::TempPath missing("missing.exr");
    expectExrRejected(missing.path());

    test::TempPath text("text.exr");
    writeBytes(text.path(), "this is not an image\n");
    expectExrRejected(text.path());

    // Noise, so that ZIP cannot shrink the pixel data to nothing.
    test::TempPath good("good.exr");
    ImageF image(64, 64);
    std::mt19937 rng(3);
    for (const char* name : {"R", "G", "B"}) {
        float* p = image.add(name);
        for (size_t i = 0; i < image.pixels(); ++i) p[i] = std::uniform_real_distribution<float>(0, 1)(rng);
    }
    writeExr(good.path(), image, {});
    const std::string bytes = readBytes(good.path());
    ASSERT_GT(bytes.size(), 10000u);

    test::TempPath half("truncated_half.exr");
    writeBytes(half.path(), bytes.substr(0, bytes.size() / 2));
    expectExrRejected(half.path());

    test::TempPath nearlyAll("truncated_end.exr");
    writeBytes(nearlyAll.path(), bytes.substr(0, bytes.size() - 10));
    expectExrRejected(nearlyAll.path());

    test::TempPath headerOnly("truncated_header.exr");
    writeBytes(headerOnly.path(), bytes.substr(0, 60));
    expectExrRejected(headerOnly.path());

    // Found by fuzz_image: 3.6 kB whose damaged header asks for a gigabyte of pixels. It used to
    // be allocated and filled (seconds, and the memory) before OpenEXR found the data missing;
    // now the claim is weighed against the file's size first.
    const std::string huge = std::string(XYLO_TEST_DATA_DIR) + "/images/regression-huge-window.exr";
    try {
        readExr(huge);
        ADD_FAILURE() << "read " << huge;
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("damaged OpenEXR file: its header asks for"), std::string::npos) << e.what();
    }
    // Found by fuzz_image (in CI): 2.9 kB whose string attribute claims 1.9 GB. Imf::InputFile
    // resized a string to it (out of memory under the fuzzer's 2 GB); the core reader refuses
    // the header, and so does xylo now, before Imf reads it.
    const std::string string = std::string(XYLO_TEST_DATA_DIR) + "/images/regression-huge-string.exr";
    try {
        readExr(string);
        ADD_FAILURE() << "read " << string;
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("damaged OpenEXR file: its header does not read"), std::string::npos)
            << e.what();
    }
    // Found by fuzz_image (in CI): 5.4 kB whose string attribute, behind a name longer than
    // OpenEXR's 31 bytes, declares 1.9 GB. The core reader let the header through and Imf resized
    // a string to the claim; every attribute's size is now held to what is left of the file.
    const std::string attr = std::string(XYLO_TEST_DATA_DIR) + "/images/regression-huge-attribute.exr";
    try {
        readExr(attr);
        ADD_FAILURE() << "read " << attr;
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("damaged OpenEXR file: its header attribute 'xylo:source' (string) "
                                             "declares 1916744998 bytes"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Exr, WriteRejectsBadArguments) {
    test::TempPath path("bad.exr");
    EXPECT_THROW(writeExr(path.path(), ImageF(0, 3), {}), InputError);
    ImageF image(2, 2);
    image.add("R");
    ImageAttributes reserved;
    reserved.strings = {{"compression", "none"}};
    EXPECT_THROW(writeExr(path.path(), image, reserved), InputError);
    ImageAttributes twice;
    twice.numbers = {{"a", 1.0}};
    twice.vectors = {{"a", {1, 2, 3}}};
    EXPECT_THROW(writeExr(path.path(), image, twice), InputError);
    EXPECT_FALSE(fs::exists(path.path()));
}

// --- sRGB and PNG ----------------------------------------------------------------------------

TEST(Srgb, KnownValues) {
    // 0.0031308 is the end of the linear segment: 12.92 · 0.0031308 · 255 = 10.31.
    const std::vector<float> in = {0.0f, 1.0f, 0.5f, 0.0031308f, 0.0031309f, 0.18f, -1.0f, 7.0f, NAN};
    const std::vector<uint8_t> expected = {0, 255, 188, 10, 10, 118, 0, 255, 0};
    const int n = static_cast<int>(in.size());
    const std::vector<uint8_t> rgb = toSrgb8(in.data(), in.data(), in.data(), n, 1);
    ASSERT_EQ(rgb.size(), in.size() * 3);
    for (int i = 0; i < n; ++i) {
        EXPECT_EQ(rgb[3 * i], expected[i]) << "linear " << in[i];
        EXPECT_EQ(rgb[3 * i + 1], expected[i]);
        EXPECT_EQ(rgb[3 * i + 2], expected[i]);
    }
    // Channels stay apart.
    const float r = 1, g = 0, b = 0.5f;
    EXPECT_EQ(toSrgb8(&r, &g, &b, 1, 1), (std::vector<uint8_t>{255, 0, 188}));
    EXPECT_TRUE(toSrgb8(&r, &g, &b, 0, 1).empty());
}

TEST(Png, RoundTripExact) {
    test::TempPath path("round.png");
    const int w = 13, h = 7;
    std::vector<uint8_t> rgb(w * h * 3);
    std::mt19937 rng(5);
    for (uint8_t& c : rgb) c = static_cast<uint8_t>(rng());
    writePng(path.path(), w, h, rgb.data());
    int rw = 0, rh = 0;
    EXPECT_EQ(readPng(path.path(), rw, rh), rgb);
    EXPECT_EQ(rw, w);
    EXPECT_EQ(rh, h);
}

TEST(Png, RejectsBadFiles) {
    int w = 0, h = 0;
    test::TempPath missing("missing.png");
    EXPECT_THROW(readPng(missing.path(), w, h), InputError);
    test::TempPath text("text.png");
    writeBytes(text.path(), "not a png at all");
    EXPECT_THROW(readPng(text.path(), w, h), InputError);

    test::TempPath good("good.png");
    std::vector<uint8_t> rgb(32 * 32 * 3);
    std::mt19937 rng(6);
    for (uint8_t& c : rgb) c = static_cast<uint8_t>(rng());
    writePng(good.path(), 32, 32, rgb.data());
    const std::string bytes = readBytes(good.path());
    test::TempPath truncated("truncated.png");
    writeBytes(truncated.path(), bytes.substr(0, bytes.size() / 2));
    try {
        readPng(truncated.path(), w, h);
        ADD_FAILURE() << "truncated PNG accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(truncated.path()), std::string::npos) << e.what();
    }
    // A flipped byte in the image data fails its CRC.
    std::string corrupt = bytes;
    corrupt[bytes.size() / 2] ^= 0x5a;
    test::TempPath bad("corrupt.png");
    writeBytes(bad.path(), corrupt);
    EXPECT_THROW(readPng(bad.path(), w, h), InputError);

    EXPECT_THROW(writePng(good.path(), 0, 5, rgb.data()), InputError);
}

// --- GIF -------------------------------------------------------------------------------------

/// Reads a GIF with giflib's slurp reader; null (and a test failure) if it cannot.
struct SlurpedGif {
    GifFileType* gif = nullptr;
    explicit SlurpedGif(const std::string& path) {
        int error = 0;
        gif = DGifOpenFileName(path.c_str(), &error);
        if (!gif) {
            ADD_FAILURE() << "DGifOpenFileName: " << GifErrorString(error);
            return;
        }
        if (DGifSlurp(gif) != GIF_OK) ADD_FAILURE() << "DGifSlurp: " << GifErrorString(gif->Error);
    }
    ~SlurpedGif() {
        if (gif) DGifCloseFile(gif, nullptr);
    }
    bool hasLoopExtension() const {
        // giflib attaches extensions read before an image to that image.
        for (int i = 0; i < gif->ImageCount; ++i) {
            const SavedImage& image = gif->SavedImages[i];
            for (int e = 0; e + 1 < image.ExtensionBlockCount; ++e) {
                const ExtensionBlock& app = image.ExtensionBlocks[e];
                const ExtensionBlock& sub = image.ExtensionBlocks[e + 1];
                if (app.Function == APPLICATION_EXT_FUNC_CODE && app.ByteCount == 11 &&
                    std::memcmp(app.Bytes, "NETSCAPE2.0", 11) == 0 && sub.Function == CONTINUE_EXT_FUNC_CODE &&
                    sub.ByteCount == 3 && sub.Bytes[0] == 1)
                    return true;
            }
        }
        return false;
    }
};

TEST(Gif, ThreeFramesLoopDelayAndColours) {
    test::TempPath path("sweep.gif");
    const int w = 16, h = 12;
    std::vector<std::vector<uint8_t>> frames(3, std::vector<uint8_t>(w * h * 3));
    const uint8_t colours[3][3] = {{230, 20, 20}, {20, 200, 40}, {30, 60, 220}};
    for (int f = 0; f < 3; ++f)
        for (int i = 0; i < w * h; ++i)
            for (int c = 0; c < 3; ++c) frames[f][3 * i + c] = colours[f][c];
    // A gradient in the last frame, so the quantiser has work to do.
    for (int x = 0; x < w; ++x) frames[2][3 * x] = static_cast<uint8_t>(x * 16);
    writeGif(path.path(), w, h, frames, 7, true);

    SlurpedGif g(path.path());
    ASSERT_NE(g.gif, nullptr);
    EXPECT_EQ(g.gif->ImageCount, 3);
    EXPECT_EQ(g.gif->SWidth, w);
    EXPECT_EQ(g.gif->SHeight, h);
    EXPECT_TRUE(g.hasLoopExtension());
    for (int f = 0; f < g.gif->ImageCount; ++f) {
        GraphicsControlBlock gcb;
        ASSERT_EQ(DGifSavedExtensionToGCB(g.gif, f, &gcb), GIF_OK);
        EXPECT_EQ(gcb.DelayTime, 7);
        const SavedImage& image = g.gif->SavedImages[f];
        EXPECT_EQ(image.ImageDesc.Width, w);
        EXPECT_EQ(image.ImageDesc.Height, h);
        ASSERT_NE(image.ImageDesc.ColorMap, nullptr);
        // Pixel (5, 1): away from the gradient row. giflib quantises to 5 bits per channel.
        const GifColorType c = image.ImageDesc.ColorMap->Colors[image.RasterBits[1 * w + 5]];
        EXPECT_NEAR(c.Red, colours[f][0], 8) << "frame " << f;
        EXPECT_NEAR(c.Green, colours[f][1], 8) << "frame " << f;
        EXPECT_NEAR(c.Blue, colours[f][2], 8) << "frame " << f;
    }

    test::TempPath once("once.gif");
    writeGif(once.path(), w, h, frames, 7, false);
    SlurpedGif g1(once.path());
    ASSERT_NE(g1.gif, nullptr);
    EXPECT_EQ(g1.gif->ImageCount, 3);
    EXPECT_FALSE(g1.hasLoopExtension());

    frames[1].pop_back();
    EXPECT_THROW(writeGif(path.path(), w, h, frames, 7, true), InputError);
    EXPECT_THROW(writeGif(path.path(), w, h, {}, 7, true), InputError);
}

// --- LIC -------------------------------------------------------------------------------------

/// Mean squared difference between pixels (x, y) and (x + dx, y + dy), over all such pairs.
double meanSquaredStep(const std::vector<float>& img, int w, int h, int dx, int dy) {
    double sum = 0;
    long count = 0;
    for (int y = std::max(0, -dy); y < std::min(h, h - dy); ++y)
        for (int x = std::max(0, -dx); x < std::min(w, w - dx); ++x) {
            const double d = double(img[size_t(y) * w + x]) - img[size_t(y + dy) * w + x + dx];
            sum += d * d;
            ++count;
        }
    return sum / count;
}

TEST(Lic, UniformHorizontalFieldGivesStreaks) {
    const int w = 96, h = 64, half = 10;
    std::vector<float> u(w * h, 1.0f), v(w * h, 0.0f);
    const std::vector<float> g = lineIntegralConvolution(u.data(), v.data(), w, h, half, 42);
    ASSERT_EQ(g.size(), size_t(w * h));
    EXPECT_EQ(*std::min_element(g.begin(), g.end()), 0.0f);
    EXPECT_EQ(*std::max_element(g.begin(), g.end()), 1.0f);
    // Every pixel averages 41 noise samples (2 per pixel over ±10 px). Along a row, neighbours
    // share all but ~3 of ~21 pixels: E[Δ²] ∝ 1² + 1² + 2² = 6; across rows the windows are
    // independent: E[Δ²] ∝ 2·(1 + 20·2²) = 162. Interior ratio 6/162 ≈ 0.037 (measured 0.032 to
    // 0.038 over five seeds; no streaks would give 1). The bound, 0.1, leaves room for windows
    // cut short at the left and right borders and for the scatter of a mean over ~6000 pairs.
    const double along = meanSquaredStep(g, w, h, 1, 0), across = meanSquaredStep(g, w, h, 0, 1);
    EXPECT_LT(along / across, 0.1) << "along " << along << " across " << across;
}

TEST(Lic, VPointsUp) {
    // u = v = 1: up and to the right, so streaks run from (x, y) toward (x + 1, y − 1).
    const int w = 64, h = 64;
    std::vector<float> u(w * h, 1.0f), v(w * h, 1.0f);
    const std::vector<float> g = lineIntegralConvolution(u.data(), v.data(), w, h, 10, 7);
    const double along = meanSquaredStep(g, w, h, 1, -1), across = meanSquaredStep(g, w, h, 1, 1);
    // The diagonal neighbour is 1.41 px along the streak: measured 0.055; had v been taken as
    // pointing down, the streaks would run the other way and the ratio would be ≈ 19.
    EXPECT_LT(along / across, 0.25) << "along " << along << " across " << across;
}

TEST(Lic, ZeroFieldAndEdgeCases) {
    const int w = 16, h = 9;
    std::vector<float> zero(w * h, 0.0f);
    const std::vector<float> g = lineIntegralConvolution(zero.data(), zero.data(), w, h, 8, 1);
    ASSERT_EQ(g.size(), size_t(w * h));
    for (float x : g) {
        EXPECT_GE(x, 0.0f);
        EXPECT_LE(x, 1.0f);
    }
    // NaN in the field stops the streamline rather than spreading.
    std::vector<float> nanField(w * h, NAN);
    for (float x : lineIntegralConvolution(nanField.data(), nanField.data(), w, h, 8, 1)) EXPECT_FALSE(std::isnan(x));
    const float one = 1.0f;
    EXPECT_EQ(lineIntegralConvolution(&one, &one, 1, 1, 5, 1), std::vector<float>{0.5f});
    EXPECT_TRUE(lineIntegralConvolution(nullptr, nullptr, 0, 0, 5, 1).empty());
    EXPECT_THROW(lineIntegralConvolution(zero.data(), zero.data(), w, h, -1, 1), InputError);
}

TEST(Lic, DeterministicAcrossCallsAndThreads) {
    const int w = 80, h = 60;
    std::vector<float> u(w * h), v(w * h);
    // A vortex: curved streamlines, and a zero at the centre.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float px = x + 0.5f - w / 2.0f, pyUp = h / 2.0f - (y + 0.5f);
            u[y * w + x] = -pyUp;
            v[y * w + x] = px;
        }
    const std::vector<float> a = lineIntegralConvolution(u.data(), v.data(), w, h, 12, 99);
    const std::vector<float> b = lineIntegralConvolution(u.data(), v.data(), w, h, 12, 99);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
    {
        tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
        const std::vector<float> c = lineIntegralConvolution(u.data(), v.data(), w, h, 12, 99);
        EXPECT_EQ(std::memcmp(a.data(), c.data(), a.size() * sizeof(float)), 0);
    }
    EXPECT_NE(lineIntegralConvolution(u.data(), v.data(), w, h, 12, 100), a);
}

}  // namespace
}  // namespace xylo
