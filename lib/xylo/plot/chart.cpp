// Fit charts with cairo: two panels sharing an x axis, 1-2-5 ticks, toy-API text, on the one canvas (PNG or SVG).
#include "xylo/plot/chart.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>

#include <cairo-svg.h>
#include <cairo.h>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/plot/canvas.h"

namespace xylo {

namespace {

namespace fs = std::filesystem;

enum class Format { Png, Svg };

constexpr int kMinWidthPx = 320, kMinHeightPx = 240, kMaxSidePx = 16384;
// Larger magnitudes are skipped like NaN: the padded range must stay finite.
constexpr double kMaxAbs = 1e300;
constexpr double kPi = 3.14159265358979323846;

struct Rgb {
    double r, g, b;
};
constexpr Rgb kInk{0, 0, 0};
constexpr Rgb kGrid{0.90, 0.90, 0.90};
constexpr Rgb kPoint{0.12, 0.40, 0.70};
constexpr Rgb kOutlier{0.55, 0.55, 0.55};
constexpr Rgb kCurve{0.84, 0.15, 0.16};
constexpr Rgb kZero{0.45, 0.45, 0.45};

Format formatOf(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".png") return Format::Png;
    if (ext == ".svg") return Format::Svg;
    throw InputError(path + ": unknown plot format " + (ext.empty() ? "(no extension)" : "\"" + ext + "\"") +
                     "; expected .png or .svg");
}

bool usable(double v) { return std::isfinite(v) && std::fabs(v) <= kMaxAbs; }
bool usable(const PlotSeries& s, size_t i) { return usable(s.x[i]) && usable(s.y[i]); }

/// Lowest and highest usable value seen.
struct Extent {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    void add(double v) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    bool empty() const { return !(lo <= hi); }
};

struct Range {
    double lo, hi;
    double span() const { return hi - lo; }
};

/// The extent padded by 5 % of its span; one value is widened by 10 % of its magnitude (±1 at 0).
Range paddedRange(const Extent& e, Range ifEmpty) {
    if (e.empty()) return ifEmpty;
    const double span = e.hi - e.lo;
    const double mag = std::max(std::fabs(e.lo), std::fabs(e.hi));
    // A span lost in rounding (all-equal values) counts as one value.
    if (!(span > mag * 1e-12)) {
        const double half = mag > 0 ? 0.1 * mag : 1.0;
        return {e.lo - half, e.hi + half};
    }
    return {e.lo - 0.05 * span, e.hi + 0.05 * span};
}

/// A tick step mantissa × 10^exponent with mantissa 1, 2 or 5.
struct Step {
    int mantissa = 1, exponent = 0;
    double value() const { return mantissa * std::pow(10.0, exponent); }
    // i × step, divided rather than multiplied for negative exponents so 3 × 0.1 prints as 0.3.
    double at(long i) const {
        return exponent >= 0 ? double(i) * mantissa * std::pow(10.0, exponent)
                             : double(i) * mantissa / std::pow(10.0, -exponent);
    }
    Step next() const {
        if (mantissa == 1) return {2, exponent};
        if (mantissa == 2) return {5, exponent};
        return {1, exponent + 1};
    }
};

/// The smallest 1-2-5 step at least `rough` (> 0).
Step niceStep(double rough) {
    Step s{1, static_cast<int>(std::floor(std::log10(rough)))};
    while (s.value() < rough * (1 - 1e-9)) s = s.next();
    return s;
}

/// The multiples of `step` within `r` (at most a few hundred: the step is chosen for the pixels).
std::vector<double> ticksIn(const Range& r, const Step& step) {
    std::vector<double> t;
    const double v = step.value();
    const double first = std::ceil(r.lo / v - 1e-9), last = std::floor(r.hi / v + 1e-9);
    if (!(last - first < 1000)) return t;
    for (double i = first; i <= last; ++i) t.push_back(step.at(static_cast<long>(i)));
    return t;
}

/// A tick label that shows the step's digits exactly: fixed for ordinary magnitudes, otherwise
/// d.ddd×10^k written as "1.5e7"; a typographic minus.
std::string tickLabel(double v, const Step& step, double maxAbs) {
    if (std::fabs(v) < step.value() * 1e-6) return "0";
    char buf[64];
    if (step.exponent >= -6 && maxAbs < 1e7) {
        std::snprintf(buf, sizeof buf, "%.*f", std::max(0, -step.exponent), v);
    } else {
        const int top = static_cast<int>(std::floor(std::log10(maxAbs)));
        std::snprintf(buf, sizeof buf, "%.*e", std::max(0, top - step.exponent), v);
        // "1.50e+07" → "1.50e7", "2e-09" → "2e-9"
        std::string s = buf;
        const size_t e = s.find('e');
        std::string mant = s.substr(0, e), expo = s.substr(e + 1);
        const bool negExp = expo[0] == '-';
        expo = expo.substr(1);
        expo.erase(0, std::min(expo.find_first_not_of('0'), expo.size() - 1));
        std::snprintf(buf, sizeof buf, "%se%s%s", mant.c_str(), negExp ? "-" : "", expo.c_str());
    }
    std::string s = buf;
    if (!s.empty() && s[0] == '-') s = "\u2212" + s.substr(1);
    size_t e = s.find("e-");
    if (e != std::string::npos) s = s.substr(0, e + 1) + "\u2212" + s.substr(e + 2);
    return s;
}

// ---------------------------------------------------------------------------------------------
// Drawing helpers


void setColor(cairo_t* cr, const Rgb& c, double alpha = 1) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

void setFont(cairo_t* cr, double sizePx, bool bold = false) {
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, sizePx);
}

double textWidth(cairo_t* cr, const std::string& s) {
    cairo_text_extents_t te;
    cairo_text_extents(cr, s.c_str(), &te);
    return te.x_advance;
}

/// Ascent + descent of the current font, px.
double lineHeight(cairo_t* cr) {
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    return fe.ascent + fe.descent;
}

/// Draws `s` with its anchor at (x, y): ax 0/0.5/1 = left/centre/right, ay 0/0.5/1 = top of
/// the font's ascent / middle / bottom of its descent.
void drawText(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay) {
    if (s.empty()) return;
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    const double w = textWidth(cr, s);
    cairo_move_to(cr, x - ax * w, y - ay * (fe.ascent + fe.descent) + fe.ascent);
    cairo_show_text(cr, s.c_str());
    cairo_new_path(cr);
}

/// A 1-px-wide line's coordinate on a pixel centre, so frames and grid stay crisp.
double crisp(double v) { return std::floor(v) + 0.5; }

struct Rect {
    double x0, y0, x1, y1;
    double w() const { return x1 - x0; }
    double h() const { return y1 - y0; }
    bool contains(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};

/// A panel: its pixel rectangle and the data ranges it maps (y up).
struct Panel {
    Rect box;
    Range x, y;
    double px(double v) const { return box.x0 + (v - x.lo) / x.span() * box.w(); }
    double py(double v) const { return box.y1 - (v - y.lo) / y.span() * box.h(); }
};

struct Style {
    double u;  // scale: 1 at 1000 × 700 px
    // Text shrinks with the picture only down to 3/4 of its size, so small plots stay readable.
    double t() const { return std::max(u, 0.75); }
    double tickFont() const { return 13 * t(); }
    double labelFont() const { return 15 * t(); }
    double titleFont() const { return 19 * t(); }
    double noteFont() const { return 13 * t(); }
    double tickLen() const { return 5 * u; }
    double markerR() const { return 3.2 * t(); }
    double line() const { return std::max(1.0, std::round(u)); }
};

void drawMarkers(cairo_t* cr, const Panel& p, const PlotSeries& s, const Style& st, bool hollow) {
    const double r = hollow ? st.markerR() * 1.15 : st.markerR();
    for (size_t i = 0; i < s.x.size(); ++i) {
        if (!usable(s, i)) continue;
        cairo_new_sub_path(cr);
        cairo_arc(cr, p.px(s.x[i]), p.py(s.y[i]), r, 0, 2 * kPi);
    }
    if (hollow) {
        setColor(cr, kOutlier);
        cairo_set_line_width(cr, 1.3 * st.t());
        cairo_stroke(cr);
    } else {
        setColor(cr, kPoint, 0.85);
        cairo_fill(cr);
    }
}

void drawPolyline(cairo_t* cr, const Panel& p, const PlotSeries& s, const Style& st) {
    bool open = false;
    for (size_t i = 0; i < s.x.size(); ++i) {
        if (!usable(s, i)) {
            open = false;
            continue;
        }
        if (open) cairo_line_to(cr, p.px(s.x[i]), p.py(s.y[i]));
        else cairo_move_to(cr, p.px(s.x[i]), p.py(s.y[i]));
        open = true;
    }
    setColor(cr, kCurve);
    cairo_set_line_width(cr, 2 * st.t());
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_stroke(cr);
}

/// Grid lines (under the data) at the ticks.
void drawGrid(cairo_t* cr, const Panel& p, const std::vector<double>& xt, const std::vector<double>& yt,
              const Style& st) {
    setColor(cr, kGrid);
    cairo_set_line_width(cr, st.line());
    for (double v : xt) {
        cairo_move_to(cr, crisp(p.px(v)), p.box.y0);
        cairo_line_to(cr, crisp(p.px(v)), p.box.y1);
    }
    for (double v : yt) {
        cairo_move_to(cr, p.box.x0, crisp(p.py(v)));
        cairo_line_to(cr, p.box.x1, crisp(p.py(v)));
    }
    cairo_stroke(cr);
}

/// Frame, outward tick marks on the left and bottom, and the tick labels (x labels optional).
void drawAxes(cairo_t* cr, const Panel& p, const std::vector<double>& xt, const Step& xs,
              const std::vector<double>& yt, const Step& ys, bool xLabels, const Style& st) {
    const Rect b{crisp(p.box.x0), crisp(p.box.y0), crisp(p.box.x1), crisp(p.box.y1)};
    setColor(cr, kInk);
    cairo_set_line_width(cr, st.line());
    cairo_rectangle(cr, b.x0, b.y0, b.w(), b.h());
    for (double v : xt) {
        cairo_move_to(cr, crisp(p.px(v)), b.y1);
        cairo_line_to(cr, crisp(p.px(v)), b.y1 + st.tickLen());
    }
    for (double v : yt) {
        cairo_move_to(cr, b.x0, crisp(p.py(v)));
        cairo_line_to(cr, b.x0 - st.tickLen(), crisp(p.py(v)));
    }
    cairo_stroke(cr);

    setFont(cr, st.tickFont());
    const double yMax = std::max(std::fabs(p.y.lo), std::fabs(p.y.hi));
    for (double v : yt) drawText(cr, tickLabel(v, ys, yMax), b.x0 - st.tickLen() - 4 * st.u, p.py(v), 1, 0.5);
    if (xLabels) {
        const double xMax = std::max(std::fabs(p.x.lo), std::fabs(p.x.hi));
        for (double v : xt) drawText(cr, tickLabel(v, xs, xMax), p.px(v), b.y1 + st.tickLen() + 3 * st.u, 0.5, 0);
    }
}

/// A y step for `r` over `heightPx`: labels at least ~2.2 line heights apart.
Step yStep(cairo_t* cr, const Range& r, double heightPx, const Style& st) {
    setFont(cr, st.tickFont());
    const double minGapPx = std::max(2.2 * lineHeight(cr), 40 * st.t());
    Step s = niceStep(r.span() * minGapPx / std::max(heightPx, 1.0));
    while (s.value() / r.span() * heightPx < minGapPx * (1 - 1e-9)) s = s.next();
    return s;
}

/// An x step for `r` over `widthPx` whose labels do not touch (~80 px apart at least).
Step xStep(cairo_t* cr, const Range& r, double widthPx, const Style& st) {
    setFont(cr, st.tickFont());
    Step s = niceStep(r.span() * 80 * st.t() / std::max(widthPx, 1.0));
    const double maxAbs = std::max(std::fabs(r.lo), std::fabs(r.hi));
    for (int guard = 0; guard < 40; ++guard, s = s.next()) {
        double widest = 0;
        for (double v : ticksIn(r, s)) widest = std::max(widest, textWidth(cr, tickLabel(v, s, maxAbs)));
        if (s.value() / r.span() * widthPx >= widest + 14 * st.t()) break;
    }
    return s;
}

double widestLabel(cairo_t* cr, const std::vector<double>& t, const Step& s, const Range& r, const Style& st) {
    setFont(cr, st.tickFont());
    const double maxAbs = std::max(std::fabs(r.lo), std::fabs(r.hi));
    double w = 0;
    for (double v : t) w = std::max(w, textWidth(cr, tickLabel(v, s, maxAbs)));
    return w;
}

/// A y-axis label, rotated, centred on the panel's height; shrunk to fit it if needed.
void drawYLabel(cairo_t* cr, const std::string& s, double xCentre, const Rect& box, const Style& st) {
    if (s.empty()) return;
    setFont(cr, st.labelFont());
    const double w = textWidth(cr, s);
    if (w > box.h()) setFont(cr, st.labelFont() * box.h() / w);
    cairo_save(cr);
    cairo_translate(cr, xCentre, 0.5 * (box.y0 + box.y1));
    cairo_rotate(cr, -kPi / 2);
    setColor(cr, kInk);
    drawText(cr, s, 0, 0, 0.5, 0.5);
    cairo_restore(cr);
}

size_t countUsable(const PlotSeries& s) {
    size_t n = 0;
    for (size_t i = 0; i < s.x.size(); ++i) n += usable(s, i);
    return n;
}

/// The legend (one row per non-empty series) and the notes, measured for the current style.
struct NotesBox {
    enum class Key { Point, Outlier, Curve, None };
    struct Row {
        Key key;
        std::string text;
    };
    std::vector<Row> rows;
    double lineH = 0, lh = 0, pad = 0, keyW = 0, w = 0, h = 0;  // px

    /// maxW: the widest the box may be (px); longer notes wrap at spaces onto indented lines.
    NotesBox(cairo_t* cr, const FitPlot& plot, const Style& st, double maxW) {
        const size_t nPoints = countUsable(plot.points), nOut = countUsable(plot.outliers);
        if (nPoints) rows.push_back({Key::Point, "measured (" + std::to_string(nPoints) + ")"});
        if (nOut) rows.push_back({Key::Outlier, "outliers (" + std::to_string(nOut) + ")"});
        if (countUsable(plot.curve)) rows.push_back({Key::Curve, "fit"});
        setFont(cr, st.noteFont());
        lineH = lineHeight(cr);
        lh = 1.2 * lineH;
        pad = 8 * st.t();
        keyW = 22 * st.t();
        const double maxText = maxW - 2 * pad;
        for (const std::string& n : plot.notes) {
            std::string line;
            size_t at = 0;
            while (at <= n.size()) {
                size_t end = n.find(' ', at);
                if (end == std::string::npos) end = n.size();
                const std::string word = n.substr(at, end - at);
                const std::string longer = line.empty() ? word : line + " " + word;
                if (!line.empty() && textWidth(cr, longer) > maxText) {
                    rows.push_back({Key::None, line});
                    line = "    " + word;  // a continuation, indented
                } else {
                    line = longer;
                }
                at = end + 1;
            }
            rows.push_back({Key::None, line});
        }
        if (rows.empty()) return;
        double textW = 0;
        for (const Row& r : rows) textW = std::max(textW, textWidth(cr, r.text) + (r.key == Key::None ? 0 : keyW));
        w = textW + 2 * pad;
        h = (rows.size() - 1) * lh + lineH + 2 * pad;
    }
    bool empty() const { return rows.empty(); }

    void draw(cairo_t* cr, const Rect& b, const Style& st) const {
        cairo_rectangle(cr, crisp(b.x0), crisp(b.y0), std::round(b.w()), std::round(b.h()));
        cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
        cairo_fill_preserve(cr);
        setColor(cr, kOutlier);
        cairo_set_line_width(cr, st.line());
        cairo_stroke(cr);

        cairo_save(cr);
        cairo_rectangle(cr, b.x0, b.y0, b.w(), b.h());
        cairo_clip(cr);
        setFont(cr, st.noteFont());
        for (size_t i = 0; i < rows.size(); ++i) {
            const double top = b.y0 + pad + i * lh, mid = top + 0.5 * lineH;
            const double kx = b.x0 + pad + 0.5 * keyW - 3 * st.t();
            if (rows[i].key == Key::Point) {
                cairo_arc(cr, kx, mid, st.markerR(), 0, 2 * kPi);
                setColor(cr, kPoint, 0.85);
                cairo_fill(cr);
            } else if (rows[i].key == Key::Outlier) {
                cairo_arc(cr, kx, mid, st.markerR() * 1.15, 0, 2 * kPi);
                setColor(cr, kOutlier);
                cairo_set_line_width(cr, 1.3 * st.t());
                cairo_stroke(cr);
            } else if (rows[i].key == Key::Curve) {
                cairo_move_to(cr, kx - 8 * st.t(), mid);
                cairo_line_to(cr, kx + 8 * st.t(), mid);
                setColor(cr, kCurve);
                cairo_set_line_width(cr, 2 * st.t());
                cairo_stroke(cr);
            }
            setColor(cr, kInk);
            drawText(cr, rows[i].text, b.x0 + pad + (rows[i].key == Key::None ? 0 : keyW), top, 0, 0);
        }
        cairo_restore(cr);
    }
};

/// Where everything goes, for given data ranges and room kept free right of the panels.
struct Layout {
    Panel main, res;
    Step xs, ysMain, ysRes;
    std::vector<double> xt, ytMain, ytRes;
    double titleFont = 0, labelH = 0;
};

Layout layOut(cairo_t* cr, const FitPlot& plot, int widthPx, int heightPx, const Style& st, const Range& rx,
              const Range& ry, const Range& rr, double reserveRightPx) {
    Layout L;
    const double margin = 14 * st.u;
    // Vertical: title band, two panels 70 : 30, x tick labels and the x label.
    L.titleFont = st.titleFont();
    if (!plot.title.empty()) {
        setFont(cr, L.titleFont, true);
        const double w = textWidth(cr, plot.title);
        if (w > widthPx - 2 * margin) L.titleFont *= (widthPx - 2 * margin) / w;
    }
    setFont(cr, L.titleFont, true);
    const double top = margin + (plot.title.empty() ? 0 : lineHeight(cr) + 10 * st.u);
    setFont(cr, st.tickFont());
    const double tickTextH = lineHeight(cr);
    setFont(cr, st.labelFont());
    L.labelH = lineHeight(cr);
    const double bottom =
        heightPx - margin - (plot.xLabel.empty() ? 0 : L.labelH + 6 * st.u) - tickTextH - st.tickLen() - 3 * st.u;
    const double gap = 14 * st.u;
    const double mainH = 0.7 * (bottom - top - gap);
    Rect mainBox{0, top, 0, top + mainH}, resBox{0, top + mainH + gap, 0, bottom};

    L.ysMain = yStep(cr, ry, mainBox.h(), st);
    L.ysRes = yStep(cr, rr, resBox.h(), st);
    L.ytMain = ticksIn(ry, L.ysMain);
    L.ytRes = ticksIn(rr, L.ysRes);

    // Horizontal: room on the left for the widest y tick label of either panel.
    const double yTickW =
        std::max(widestLabel(cr, L.ytMain, L.ysMain, ry, st), widestLabel(cr, L.ytRes, L.ysRes, rr, st));
    const bool anyYLabel = !plot.yLabel.empty() || !plot.residualLabel.empty();
    mainBox.x0 = resBox.x0 = margin + (anyYLabel ? L.labelH + 8 * st.u : 0) + yTickW + st.tickLen() + 4 * st.u;
    mainBox.x1 = resBox.x1 = widthPx - margin - std::max(24 * st.u, reserveRightPx);
    L.xs = xStep(cr, rx, mainBox.w(), st);
    L.xt = ticksIn(rx, L.xs);
    L.main = {mainBox, rx, ry};
    L.res = {resBox, rx, rr};
    return L;
}

/// The notes box at corner `c` of the main panel: 0 top right, 1 top left, 2 bottom right, 3 bottom left.
Rect cornerBox(const Panel& p, const NotesBox& n, int c, const Style& st) {
    const double inset = 8 * st.u;
    const double w = std::min(n.w, p.box.w() - 2 * inset), h = std::min(n.h, p.box.h() - 2 * inset);
    const double x0 = (c % 2 == 0) ? p.box.x1 - inset - w : p.box.x0 + inset;
    const double y0 = (c < 2) ? p.box.y0 + inset : p.box.y1 - inset - h;
    return {x0, y0, x0 + w, y0 + h};
}

/// Calls f(x, y) for every usable vertex of the main panel's series.
template <class F>
void forEachMainVertex(const FitPlot& plot, F f) {
    for (const PlotSeries* s : {&plot.points, &plot.outliers, &plot.curve})
        for (size_t i = 0; i < s->x.size(); ++i)
            if (usable(*s, i)) f(s->x[i], s->y[i]);
}

/// Where the notes go: a corner of the main panel that covers no data; else one made free by
/// extending the y range (up for a top corner, down for a bottom one) if the data keep at least
/// 70 % of the panel's height; else a column right of the panels. Updates `ry` and `L`.
Rect placeNotes(cairo_t* cr, const FitPlot& plot, const NotesBox& notes, int widthPx, int heightPx,
                const Style& st, const Range& rx, Range& ry, const Range& rr, Layout& L) {
    const double clearPx = 4 * st.u;
    for (int c = 0; c < 4; ++c) {
        const Rect b = cornerBox(L.main, notes, c, st);
        const Rect grown{b.x0 - clearPx, b.y0 - clearPx, b.x1 + clearPx, b.y1 + clearPx};
        bool covers = false;
        forEachMainVertex(plot, [&](double x, double y) { covers = covers || grown.contains(L.main.px(x), L.main.py(y)); });
        if (!covers) return b;
    }
    // Headroom: the data under the box's columns must end a little below (above) the box.
    int bestCorner = -1;
    double bestKept = 0.7;
    Range bestRange = ry;
    for (int c = 0; c < 4; ++c) {
        const Rect b = cornerBox(L.main, notes, c, st);
        Extent under;
        forEachMainVertex(plot, [&](double x, double y) {
            const double px = L.main.px(x);
            if (px >= b.x0 - clearPx && px <= b.x1 + clearPx) under.add(y);
        });
        const double f = (c < 2 ? b.y1 - L.main.box.y0 : L.main.box.y1 - b.y0) / L.main.box.h() + 0.03;
        if (under.empty() || f >= 0.9) continue;
        // Solve py(m) = box edge for the moved end of the range (the other end stays).
        Range r = ry;
        if (c < 2) r.hi = std::max(ry.hi, (under.hi - f * ry.lo) / (1 - f));
        else r.lo = std::min(ry.lo, (under.lo - f * ry.hi) / (1 - f));
        const double kept = ry.span() / r.span();
        if (kept > bestKept) bestCorner = c, bestKept = kept, bestRange = r;
    }
    if (bestCorner >= 0) {
        ry = bestRange;
        L = layOut(cr, plot, widthPx, heightPx, st, rx, ry, rr, 0);
        return cornerBox(L.main, notes, bestCorner, st);
    }
    // A column right of the panels, at most 40 % of the width.
    const double gap = 12 * st.u, margin = 14 * st.u;
    const double w = std::min(notes.w, 0.4 * widthPx);
    L = layOut(cr, plot, widthPx, heightPx, st, rx, ry, rr, w + gap);
    const double x0 = L.main.box.x1 + gap, y0 = L.main.box.y0;
    return {x0, y0, x0 + w, std::min(y0 + notes.h, heightPx - margin)};
}

/// Draws the whole picture on `cr` (widthPx × heightPx, origin top left).
void render(cairo_t* cr, const FitPlot& plot, int widthPx, int heightPx) {
    const Style st{std::min(widthPx / 1000.0, heightPx / 700.0)};
    const double margin = 14 * st.u;

    cairo_font_options_t* fo = cairo_font_options_create();
    cairo_font_options_set_antialias(fo, CAIRO_ANTIALIAS_GRAY);
    cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_SLIGHT);
    cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);
    cairo_set_font_options(cr, fo);
    cairo_font_options_destroy(fo);

    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);

    // Ranges: x shared by both panels; the residual range symmetric about zero.
    Extent ex, ey, er;
    for (const PlotSeries* s : {&plot.points, &plot.outliers, &plot.curve, &plot.residuals})
        for (size_t i = 0; i < s->x.size(); ++i)
            if (usable(*s, i)) ex.add(s->x[i]);
    forEachMainVertex(plot, [&](double, double y) { ey.add(y); });
    for (size_t i = 0; i < plot.residuals.x.size(); ++i)
        if (usable(plot.residuals, i)) {
            er.add(std::fabs(plot.residuals.y[i]));
            er.add(-std::fabs(plot.residuals.y[i]));
        }
    const Range rx = paddedRange(ex, {0, 1});
    Range ry = paddedRange(ey, {0, 1});
    Range rr = paddedRange(er, {-1, 1});
    if (er.hi == 0) rr = {-1, 1};  // all residuals exactly zero

    Layout L = layOut(cr, plot, widthPx, heightPx, st, rx, ry, rr, 0);
    const NotesBox notes(cr, plot, st, 0.4 * widthPx);
    const Rect notesRect = notes.empty() ? Rect{} : placeNotes(cr, plot, notes, widthPx, heightPx, st, rx, ry, rr, L);
    const Panel& mainP = L.main;
    const Panel& resP = L.res;
    const double left = mainP.box.x0, right = mainP.box.x1;

    // Title, centred over the panels.
    if (!plot.title.empty()) {
        setFont(cr, L.titleFont, true);
        setColor(cr, kInk);
        const double halfW = 0.5 * textWidth(cr, plot.title);
        const double cx = std::clamp(0.5 * (left + right), margin + halfW, std::max(margin + halfW, widthPx - margin - halfW));
        drawText(cr, plot.title, cx, margin, 0.5, 0);
    }

    // Main panel.
    drawGrid(cr, mainP, L.xt, L.ytMain, st);
    cairo_save(cr);
    cairo_rectangle(cr, mainP.box.x0, mainP.box.y0, mainP.box.w(), mainP.box.h());
    cairo_clip(cr);
    drawMarkers(cr, mainP, plot.outliers, st, true);
    drawPolyline(cr, mainP, plot.curve, st);
    drawMarkers(cr, mainP, plot.points, st, false);
    cairo_restore(cr);
    if (ex.empty()) {
        setFont(cr, st.labelFont());
        setColor(cr, kOutlier);
        drawText(cr, "no data", 0.5 * (left + right), 0.5 * (mainP.box.y0 + mainP.box.y1), 0.5, 0.5);
    }
    drawAxes(cr, mainP, L.xt, L.xs, L.ytMain, L.ysMain, false, st);
    if (!notes.empty()) notes.draw(cr, notesRect, st);

    // Residual panel.
    drawGrid(cr, resP, L.xt, L.ytRes, st);
    cairo_save(cr);
    cairo_rectangle(cr, resP.box.x0, resP.box.y0, resP.box.w(), resP.box.h());
    cairo_clip(cr);
    const double dash[] = {6 * st.u, 4 * st.u};
    cairo_set_dash(cr, dash, 2, 0);
    setColor(cr, kZero);
    cairo_set_line_width(cr, st.line());
    cairo_move_to(cr, resP.box.x0, crisp(resP.py(0)));
    cairo_line_to(cr, resP.box.x1, crisp(resP.py(0)));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    drawMarkers(cr, resP, plot.residuals, st, false);
    cairo_restore(cr);
    drawAxes(cr, resP, L.xt, L.xs, L.ytRes, L.ysRes, true, st);

    // Axis labels.
    setColor(cr, kInk);
    const double yLabelX = margin + 0.5 * L.labelH;
    drawYLabel(cr, plot.yLabel, yLabelX, mainP.box, st);
    drawYLabel(cr, plot.residualLabel, yLabelX, resP.box, st);
    if (!plot.xLabel.empty()) {
        setFont(cr, st.labelFont());
        setColor(cr, kInk);
        drawText(cr, plot.xLabel, 0.5 * (left + right), heightPx - margin, 0.5, 1);
    }
}

void checkSeries(const std::string& path, const PlotSeries& s, const char* name) {
    if (s.x.size() != s.y.size())
        throw InputError(path + ": plot series " + name + ": x has " + std::to_string(s.x.size()) +
                         " values, y has " + std::to_string(s.y.size()));
}

/// The SVG's <title> and <desc>: cairo writes text as glyph outlines, which nothing can search.
SvgText svgText(const FitPlot& plot) {
    std::string desc;
    for (const std::string* s : {&plot.xLabel, &plot.yLabel, &plot.residualLabel})
        if (!s->empty()) desc += (desc.empty() ? "" : "; ") + *s;
    for (const std::string& n : plot.notes) desc += (desc.empty() ? "" : "; ") + n;
    return {plot.title, desc};
}

}  // namespace

void checkPlotPath(const std::string& path) { formatOf(path); }

void writeFitPlot(const std::string& path, const FitPlot& plot, int widthPx, int heightPx) {
    const Format format = formatOf(path);
    if (widthPx < kMinWidthPx || widthPx > kMaxSidePx || heightPx < kMinHeightPx || heightPx > kMaxSidePx)
        throw InputError(path + ": plot size " + std::to_string(widthPx) + "x" + std::to_string(heightPx) +
                         " px: expected a width of " + std::to_string(kMinWidthPx) + ".." +
                         std::to_string(kMaxSidePx) + " and a height of " + std::to_string(kMinHeightPx) + ".." +
                         std::to_string(kMaxSidePx));
    checkSeries(path, plot.points, "points");
    checkSeries(path, plot.outliers, "outliers");
    checkSeries(path, plot.curve, "curve");
    checkSeries(path, plot.residuals, "residuals");
    checkWritable(path);
    writeCanvas(path, format == Format::Png ? CanvasFormat::Png : CanvasFormat::Svg, widthPx, heightPx,
                [&](cairo_t* cr) { render(cr, plot, widthPx, heightPx); }, svgText(plot));
}

}  // namespace xylo
