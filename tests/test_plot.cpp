// Fit plots: PNG size and content, SVG text, rejected paths and sizes, degenerate data, determinism.
#include <gtest/gtest.h>

#include <cairo.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "test_util.h"
#include "xylo/core/error.h"
#include "xylo/plot/chart.h"

namespace xylo {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

using test::TempDir;

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// A wavy-grain fit: tan α = 0.02 + 0.08 sin(2π y / 60 mm), 120 points with a little noise, 3 outliers.
FitPlot wavyPlot() {
    FitPlot p;
    p.title = "Wavy grain fit";
    p.xLabel = "y (mm)";
    p.yLabel = "grain slope tan \u03b1";
    p.residualLabel = "residual";
    auto model = [](double y) { return 0.02 + 0.08 * std::sin(2 * kPi * y / 60.0); };
    for (int i = 0; i < 120; ++i) {
        const double y = 2.5 * i;
        const double noise = 0.006 * std::sin(12.9898 * i) * std::cos(78.233 * i);  // fixed, no generator
        if (i % 40 == 17) {
            p.outliers.x.push_back(y);
            p.outliers.y.push_back(model(y) + 0.09);
            continue;
        }
        p.points.x.push_back(y);
        p.points.y.push_back(model(y) + noise);
        p.residuals.x.push_back(y);
        p.residuals.y.push_back(noise);
    }
    for (int i = 0; i <= 600; ++i) {
        p.curve.x.push_back(0.5 * i);
        p.curve.y.push_back(model(0.5 * i));
    }
    p.notes = {"model: wavy", "g1 = 0.0201 \u00b1 0.0006", "A = 0.0797 \u00b1 0.0008", "L = 60.02 \u00b1 0.05 mm",
               "RMS residual 0.0031"};
    return p;
}

/// Width and height from a PNG's IHDR chunk (bytes 16..23, big-endian).
void pngSize(const std::string& path, uint32_t& w, uint32_t& h) {
    const std::string b = readBytes(path);
    ASSERT_GE(b.size(), 24u);
    ASSERT_EQ(b.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    ASSERT_EQ(b.substr(12, 4), "IHDR");
    auto be32 = [&](size_t o) {
        return (uint32_t(uint8_t(b[o])) << 24) | (uint32_t(uint8_t(b[o + 1])) << 16) |
               (uint32_t(uint8_t(b[o + 2])) << 8) | uint32_t(uint8_t(b[o + 3]));
    };
    w = be32(16);
    h = be32(20);
}

/// A PNG read back with cairo; counts pixels by kind within row bands.
class Picture {
public:
    explicit Picture(const std::string& path) : mSurface(cairo_image_surface_create_from_png(path.c_str())) {}
    ~Picture() { cairo_surface_destroy(mSurface); }
    bool ok() const { return cairo_surface_status(mSurface) == CAIRO_STATUS_SUCCESS; }
    int width() const { return cairo_image_surface_get_width(mSurface); }
    int height() const { return cairo_image_surface_get_height(mSurface); }

    /// The pixel at (x, y) as 0xRRGGBB.
    uint32_t pixel(int x, int y) const {
        cairo_surface_flush(mSurface);
        const unsigned char* data = cairo_image_surface_get_data(mSurface);
        uint32_t px;
        std::memcpy(&px, data + size_t(y) * cairo_image_surface_get_stride(mSurface) + 4 * size_t(x), 4);
        return px & 0xffffff;
    }

    /// Pixels in rows [y0, y1) and columns [x0, x1) (fractions of the size) with `pred(r, g, b)`.
    template <class Pred>
    int count(double y0, double y1, Pred pred, double x0 = 0, double x1 = 1) const {
        int n = 0;
        for (int y = int(y0 * height()); y < int(y1 * height()); ++y)
            for (int x = int(x0 * width()); x < int(x1 * width()); ++x) {
                const uint32_t px = pixel(x, y);
                n += pred(int(px >> 16), int((px >> 8) & 255), int(px & 255));
            }
        return n;
    }

private:
    cairo_surface_t* mSurface;
};

bool isBlue(int r, int g, int b) { return b > 150 && b > r + 60 && b > g + 20; }
bool isRed(int r, int g, int b) { return r > 150 && r > g + 80 && r > b + 80; }
bool isDark(int r, int g, int b) { return r < 100 && g < 100 && b < 100; }

TEST(FitPlot, PngHasTheRequestedSizeAndShowsEveryPart) {
    TempDir dir;
    const std::string path = dir.file("fit.png");
    writeFitPlot(path, wavyPlot(), 900, 640);
    uint32_t w = 0, h = 0;
    pngSize(path, w, h);
    EXPECT_EQ(w, 900u);
    EXPECT_EQ(h, 640u);

    Picture pic(path);
    ASSERT_TRUE(pic.ok());
    EXPECT_EQ(pic.width(), 900);
    EXPECT_EQ(pic.height(), 640);
    // Main panel (roughly 8–62 % of the height): points and the curve; residual panel (72–88 %): points.
    EXPECT_GT(pic.count(0.10, 0.60, isBlue), 500);
    EXPECT_GT(pic.count(0.10, 0.60, isRed), 500);
    EXPECT_GT(pic.count(0.72, 0.88, isBlue), 300);
    EXPECT_EQ(pic.count(0.72, 0.88, isRed), 0);  // the curve stays in its panel
    // Title text: dark pixels in the top band, and none there without a title.
    EXPECT_GT(pic.count(0.0, 0.045, isDark), 100);
    FitPlot untitled = wavyPlot();
    untitled.title.clear();
    const std::string path2 = dir.file("untitled.png");
    writeFitPlot(path2, untitled, 900, 640);
    Picture pic2(path2);
    ASSERT_TRUE(pic2.ok());
    EXPECT_EQ(pic2.count(0.0, 0.015, isDark), 0);
}

/// Pixels that differ between two pictures of one size, in rows [y0, y1) and columns [x0, x1) (fractions).
int differing(const Picture& a, const Picture& b, double y0, double y1, double x0, double x1) {
    int n = 0;
    for (int y = int(y0 * a.height()); y < int(y1 * a.height()); ++y)
        for (int x = int(x0 * a.width()); x < int(x1 * a.width()); ++x) n += a.pixel(x, y) != b.pixel(x, y);
    return n;
}

TEST(FitPlot, TextIsDrawnInTheLabelAreas) {
    // Labels of blanks keep the layout and draw nothing, so the pictures differ only where the
    // labels' glyphs are: fonts work headless.
    TempDir dir;
    FitPlot blank = wavyPlot();
    blank.xLabel = blank.yLabel = blank.residualLabel = "   ";
    writeFitPlot(dir.file("labels.png"), wavyPlot());
    writeFitPlot(dir.file("blank.png"), blank);
    Picture with(dir.file("labels.png")), without(dir.file("blank.png"));
    ASSERT_TRUE(with.ok() && without.ok());
    ASSERT_EQ(with.width(), without.width());
    EXPECT_GT(differing(with, without, 0.95, 1.0, 0.3, 0.7), 50);   // "y (mm)" along the bottom
    EXPECT_GT(differing(with, without, 0.1, 0.6, 0.0, 0.04), 100);  // "grain slope tan α" on the left
    EXPECT_GT(differing(with, without, 0.7, 0.9, 0.0, 0.04), 50);   // "residual"
    EXPECT_EQ(differing(with, without, 0.0, 0.95, 0.05, 1.0), 0);   // nothing else changes
    EXPECT_GT(with.count(0.95, 1.0, isDark, 0.3, 0.7), 20);
}

TEST(FitPlot, SvgCarriesTitleAndLabels) {
    TempDir dir;
    const std::string path = dir.file("fit.svg");
    FitPlot p = wavyPlot();
    p.title = "Board <7> & \"oak\"";
    writeFitPlot(path, p, 1000, 700);
    const std::string svg = readBytes(path);
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
    EXPECT_NE(svg.find("width=\"1000px\""), std::string::npos);
    EXPECT_NE(svg.find("height=\"700px\""), std::string::npos);
    EXPECT_NE(svg.find("<title>Board &lt;7&gt; &amp; &quot;oak&quot;</title>"), std::string::npos);
    EXPECT_NE(svg.find("y (mm)"), std::string::npos);
    EXPECT_NE(svg.find("grain slope tan \u03b1"), std::string::npos);
    EXPECT_NE(svg.find("residual"), std::string::npos);
    EXPECT_NE(svg.find("L = 60.02 \u00b1 0.05 mm"), std::string::npos);
    EXPECT_NE(svg.find("glyph"), std::string::npos);  // the text itself, as cairo's glyph outlines
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

TEST(FitPlot, UnknownExtensionIsAnInputErrorAndWritesNothing) {
    TempDir dir;
    for (const std::string name : {"fit.jpg", "fit", "fit.png.bak", "fit.pdf"}) {
        const std::string path = dir.file(name);
        try {
            writeFitPlot(path, wavyPlot());
            ADD_FAILURE() << path << ": expected InputError";
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << msg;
            EXPECT_NE(msg.find(".png"), std::string::npos) << msg;
            EXPECT_NE(msg.find(".svg"), std::string::npos) << msg;
        }
        EXPECT_THROW(checkPlotPath(path), InputError);
    }
    EXPECT_EQ(dir.entries(), 0u);
    EXPECT_NO_THROW(checkPlotPath("a/b/FIT.PNG"));
    EXPECT_NO_THROW(checkPlotPath("fit.Svg"));
}

TEST(FitPlot, BadSizesSeriesAndFoldersAreInputErrors) {
    TempDir dir;
    const std::string path = dir.file("fit.png");
    EXPECT_THROW(writeFitPlot(path, wavyPlot(), 10, 700), InputError);
    EXPECT_THROW(writeFitPlot(path, wavyPlot(), 1000, 0), InputError);
    EXPECT_THROW(writeFitPlot(path, wavyPlot(), 100000, 700), InputError);
    FitPlot uneven = wavyPlot();
    uneven.curve.y.pop_back();
    EXPECT_THROW(writeFitPlot(path, uneven), InputError);
    EXPECT_THROW(writeFitPlot(dir.file("missing/fit.png"), wavyPlot()), InputError);
    EXPECT_EQ(dir.entries(), 0u);

    // A failure leaves an existing file as it was.
    {
        std::ofstream(path) << "old";
    }
    EXPECT_THROW(writeFitPlot(path, uneven), InputError);
    EXPECT_EQ(readBytes(path), "old");
    writeFitPlot(dir.file("FIT.PNG"), wavyPlot(), 400, 300);  // extensions are case-insensitive
    uint32_t w = 0, h = 0;
    pngSize(dir.file("FIT.PNG"), w, h);
    EXPECT_EQ(w, 400u);
    EXPECT_EQ(h, 300u);
}

TEST(FitPlot, DegenerateDataDrawWithoutTrouble) {
    TempDir dir;
    std::vector<std::pair<std::string, FitPlot>> cases;
    cases.push_back({"empty", FitPlot{}});
    {
        FitPlot p;
        p.title = "one point";
        p.points = {{5.0}, {0.3}};
        p.residuals = {{5.0}, {0.0}};
        cases.push_back({"single", p});
    }
    {
        FitPlot p = wavyPlot();
        for (double& y : p.points.y) y = 0.25;
        for (double& y : p.curve.y) y = 0.25;
        for (double& y : p.residuals.y) y = 0;
        p.outliers = {};
        cases.push_back({"flat", p});
    }
    {
        FitPlot p = wavyPlot();
        p.points.y[3] = kNaN;
        p.points.x[4] = kNaN;
        p.curve.y[100] = kNaN;  // breaks the polyline
        p.curve.y[101] = std::numeric_limits<double>::infinity();
        p.residuals.y[5] = -std::numeric_limits<double>::infinity();
        cases.push_back({"nan", p});
    }
    {
        FitPlot p;
        p.points = {{kNaN, 1.0}, {2.0, kNaN}};
        p.curve = {{kNaN}, {kNaN}};
        cases.push_back({"all-nan", p});
    }
    {
        FitPlot p;
        p.points = {{-1e300, 1e300}, {1e-300, -1e-300}};
        p.residuals = {{0.0, 1e-12}, {1e-9, 3e-9}};
        p.curve = {{1e12, 1e12 + 1}, {7, 7}};
        cases.push_back({"extremes", p});
    }
    {
        FitPlot p = wavyPlot();
        p.title = std::string(300, 'W');
        p.yLabel = std::string(200, 'y');
        p.notes.assign(40, "a rather long line of notes that will not fit in the box at all, really");
        cases.push_back({"long-text", p});
    }
    for (const auto& [name, plot] : cases) {
        for (const char* ext : {".png", ".svg"}) {
            const std::string path = dir.file(name + ext);
            EXPECT_NO_THROW(writeFitPlot(path, plot, 500, 350)) << path;
            EXPECT_TRUE(fs::exists(path)) << path;
        }
        Picture pic(dir.file(name + ".png"));
        EXPECT_TRUE(pic.ok()) << name;
        EXPECT_GT(pic.count(0, 1, isDark), 0) << name;  // at least the frames
    }
}

TEST(FitPlot, SameInputSameBytes) {
    TempDir dir;
    writeFitPlot(dir.file("a.png"), wavyPlot());
    writeFitPlot(dir.file("b.png"), wavyPlot());
    EXPECT_TRUE(readBytes(dir.file("a.png")) == readBytes(dir.file("b.png")));
    writeFitPlot(dir.file("a.svg"), wavyPlot());
    writeFitPlot(dir.file("b.svg"), wavyPlot());
    EXPECT_TRUE(readBytes(dir.file("a.svg")) == readBytes(dir.file("b.svg")));
}

}  // namespace
}  // namespace xylo
