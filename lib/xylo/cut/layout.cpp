// The cutting list's picture, drawn with cairo: end face and side view of the log with the parts.
#include "xylo/cut/layout.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <cairo.h>

#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/field/wood_field.h"
#include "xylo/plot/canvas.h"

namespace xylo {

namespace {

constexpr int kWidthPx = 1500, kHeightPx = 820;

struct P2 {
    double x, y;
};

/// The convex hull of a few points (the 8 corners of a box, projected), counter-clockwise.
std::vector<P2> hull(std::vector<P2> pts) {
    std::sort(pts.begin(), pts.end(), [](const P2& a, const P2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    auto turn = [](const P2& o, const P2& a, const P2& b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); };
    std::vector<P2> h(2 * pts.size());
    size_t k = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
        while (k >= 2 && turn(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
        h[k++] = pts[i];
    }
    for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
        while (k >= t && turn(h[k - 2], h[k - 1], pts[i - 1]) <= 0) --k;
        h[k++] = pts[i - 1];
    }
    h.resize(k > 1 ? k - 1 : k);
    return h;
}

/// A colour per part: hues spread by the golden angle (distinct for neighbours in the list).
void partColour(cairo_t* cr, size_t i, double alpha) {
    const double h = std::fmod(0.08 + 0.618034 * static_cast<double>(i), 1.0) * 6.0;
    const double x = 1 - std::fabs(std::fmod(h, 2.0) - 1);
    double r = 0, g = 0, b = 0;
    switch (static_cast<int>(h)) {
        case 0: r = 1, g = x; break;
        case 1: r = x, g = 1; break;
        case 2: g = 1, b = x; break;
        case 3: g = x, b = 1; break;
        case 4: r = x, b = 1; break;
        default: r = 1, b = x; break;
    }
    cairo_set_source_rgba(cr, 0.15 + 0.7 * r, 0.15 + 0.7 * g, 0.15 + 0.7 * b, alpha);
}

struct Rect {
    double x0, y0, x1, y1;
    bool meets(const Rect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

/// A label centred at (x, y) on a white box, moved down (then up) by its height until its box
/// meets none of `taken`, and a leader line back to (x, y) when it moved; its box joins `taken`.
void label(cairo_t* cr, double x, double y, const std::string& text, double size, std::vector<Rect>& taken) {
    cairo_set_font_size(cr, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr, text.c_str(), &e);
    const double w = e.width + 4, h = e.height + 4;
    Rect r{x - w / 2, y - h / 2, x + w / 2, y + h / 2};
    for (int k = 1; k <= 24; ++k) {
        if (std::none_of(taken.begin(), taken.end(), [&](const Rect& t) { return t.meets(r); })) break;
        const double dy = (k % 2 ? 1 : -1) * ((k + 1) / 2) * (h + 1);
        r = Rect{x - w / 2, y - h / 2 + dy, x + w / 2, y + h / 2 + dy};
    }
    const double cyLabel = (r.y0 + r.y1) / 2;
    if (cyLabel != y) {
        cairo_set_source_rgba(cr, 0, 0, 0, 0.6);
        cairo_set_line_width(cr, 0.8);
        cairo_move_to(cr, x, y);
        cairo_line_to(cr, x, cyLabel < y ? r.y1 : r.y0);
        cairo_stroke(cr);
    }
    taken.push_back(r);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.8);
    cairo_rectangle(cr, r.x0, r.y0, w, h);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, r.x0 + 2 - e.x_bearing, r.y0 + 2 - e.y_bearing);
    cairo_show_text(cr, text.c_str());
}

/// The legend's rows under the side view: columns of kLegendColumnPx, rows of kLegendRowPx.
constexpr double kLegendColumnPx = 196, kLegendRowPx = 14;
int legendRows(size_t parts, double width) {
    const int columns = std::max(1, static_cast<int>(width / kLegendColumnPx));
    return static_cast<int>((parts + static_cast<size_t>(columns) - 1) / static_cast<size_t>(columns));
}

/// Where the views lie on the page: the end face at the left (+x to the right, +z down: θ grows
/// clockwise from above, docs/model.md: seen from above, looking down −y), the side view at the
/// right.
struct Page {
    static constexpr double margin = 50, top = 70;
    double faceSize, s, cx, cy;  // the end face's size (px), its scale (px per mm) and centre
    explicit Page(double rMax)
        : faceSize(kHeightPx - top - margin), s(faceSize / (2.05 * rMax)), cx(margin + faceSize / 2),
          cy(top + faceSize / 2) {}
    P2 face(double x, double z) const { return P2{cx + s * x, cy + s * z}; }
};

/// The title and the end face's caption.
void drawTitle(cairo_t* cr, const WoodField& field, size_t parts) {
    const double lengthMm = field.config().log.lengthMm, rMax = field.maxRadius();
    cairo_set_font_size(cr, 18);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, Page::margin, 32);
    const std::string title = "cutting list: " + std::to_string(parts) + " part" + (parts == 1 ? "" : "s") +
                              " from a log " + formatNumber(std::round(lengthMm)) + " mm long, " +
                              formatNumber(std::round(2 * rMax)) + " mm across";
    cairo_show_text(cr, title.c_str());
    cairo_set_font_size(cr, 13);
    cairo_move_to(cr, Page::margin, 54);
    cairo_show_text(cr, ("end face: the rings at y = " + formatNumber(std::round(lengthMm / 2)) +
                         " mm, seen from above; every part's box as seen from above").c_str());
}

/// The end face at mid-height: each year's layer, then the bark, and the pith.
void drawEndFace(cairo_t* cr, const WoodField& field, const Page& page) {
    const Rings& rings = field.rings();
    const double yMid = field.config().log.lengthMm / 2;
    const int years = static_cast<int>(std::floor(rings.years()));
    for (int t = 1; t <= years + 1; ++t) {
        const bool bark = t == years + 1;
        for (int i = 0; i <= 360; ++i) {
            const double th = kTwoPi * i / 360.0;
            const double r = bark ? field.barkRadius(th, yMid)
                                  : rings.radius(static_cast<double>(t), rings.angle(th)) - rings.taper() * yMid;
            if (r <= 0) continue;
            const P2 p = page.face(r * std::cos(th), r * std::sin(th));
            i == 0 ? cairo_move_to(cr, p.x, p.y) : cairo_line_to(cr, p.x, p.y);
        }
        cairo_close_path(cr);
        if (bark) {
            cairo_set_source_rgb(cr, 0.35, 0.2, 0.1);
            cairo_set_line_width(cr, 2.5);
        } else {
            cairo_set_source_rgba(cr, 0.55, 0.4, 0.25, t % 5 == 0 ? 0.8 : 0.4);
            cairo_set_line_width(cr, t % 5 == 0 ? 1.2 : 0.7);
        }
        cairo_stroke(cr);
    }
    cairo_set_source_rgb(cr, 0.35, 0.2, 0.1);
    const P2 pith = page.face(0, 0);
    cairo_arc(cr, pith.x, pith.y, 3, 0, kTwoPi);
    cairo_fill(cr);
}

/// The side view, unrolled: a column per part (in the order of their sides of the log), each
/// bar the part's span of heights against the log's length, numbered; under it the legend of the
/// numbers (the part's name and sawing), which the end face's boxes carry too.
void drawSideView(cairo_t* cr, const WoodField& field, const std::vector<LayoutPart>& parts, const Page& page) {
    const double lengthMm = field.config().log.lengthMm;
    const double sideLeft = Page::margin + page.faceSize + 110, sideWidth = kWidthPx - sideLeft - Page::margin;
    const double sideTop = Page::top;
    const double legendTop = kHeightPx - 16 - kLegendRowPx * std::max(3, legendRows(parts.size(), sideWidth));
    const double sideBottom = legendTop - 26;
    const double yScale = (sideBottom - sideTop) / lengthMm;
    auto sideY = [&](double y) { return sideBottom - yScale * y; };
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_font_size(cr, 13);
    cairo_move_to(cr, sideLeft, 54);
    cairo_show_text(cr, "side view: each part's heights in the log (y, mm)");
    cairo_set_source_rgb(cr, 0.96, 0.92, 0.85);
    cairo_rectangle(cr, sideLeft, sideY(lengthMm), sideWidth, sideY(0) - sideY(lengthMm));
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.35, 0.2, 0.1);
    cairo_set_line_width(cr, 2);
    cairo_rectangle(cr, sideLeft, sideY(lengthMm), sideWidth, sideY(0) - sideY(lengthMm));
    cairo_stroke(cr);
    // Height ticks every 100 mm.
    cairo_set_font_size(cr, 11);
    cairo_set_line_width(cr, 1);
    for (double y = 0; y <= lengthMm + 1e-9; y += 100) {
        cairo_set_source_rgba(cr, 0.35, 0.2, 0.1, 0.35);
        cairo_move_to(cr, sideLeft, sideY(y));
        cairo_line_to(cr, sideLeft + sideWidth, sideY(y));
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        const std::string t = formatNumber(y);
        cairo_text_extents_t e;
        cairo_text_extents(cr, t.c_str(), &e);
        cairo_move_to(cr, sideLeft - 8 - e.width, sideY(y) + 4);
        cairo_show_text(cr, t.c_str());
    }
    std::vector<size_t> columns(parts.size());
    for (size_t i = 0; i < parts.size(); ++i) columns[i] = i;
    std::stable_sort(columns.begin(), columns.end(), [&](size_t a, size_t b) {
        return parts[a].placed.azimuthDeg < parts[b].placed.azimuthDeg;
    });
    const double colWidth = parts.empty() ? 0 : sideWidth / static_cast<double>(parts.size());
    for (size_t c = 0; c < columns.size(); ++c) {
        const size_t i = columns[c];
        double yLo = 1e300, yHi = -1e300;
        for (const Vec3d& q : cornersInLog(parts[i].placed)) yLo = std::min(yLo, q.y), yHi = std::max(yHi, q.y);
        const double x0 = sideLeft + colWidth * (c + 0.2), w = colWidth * 0.6;
        cairo_rectangle(cr, x0, sideY(yHi), w, sideY(yLo) - sideY(yHi));
        partColour(cr, i, 0.45);
        cairo_fill_preserve(cr);
        partColour(cr, i, 1.0);
        cairo_set_line_width(cr, 1.5);
        cairo_stroke(cr);
        // Its number over the bar.
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_font_size(cr, 11);
        const std::string n = std::to_string(i + 1);
        cairo_text_extents_t e;
        cairo_text_extents(cr, n.c_str(), &e);
        cairo_move_to(cr, x0 + w / 2 - e.width / 2 - e.x_bearing, sideY(yHi) - 4);
        cairo_show_text(cr, n.c_str());
    }
    // The legend: each number's part and sawing, in columns under the log.
    const int legendColumns = std::max(1, static_cast<int>(sideWidth / kLegendColumnPx));
    const int rows = legendRows(parts.size(), sideWidth);
    cairo_set_font_size(cr, 11);
    for (size_t i = 0; i < parts.size(); ++i) {
        const int col = static_cast<int>(i) / rows, row = static_cast<int>(i) % rows;
        if (col >= legendColumns) break;
        const double x = sideLeft + kLegendColumnPx * col, y = legendTop + kLegendRowPx * (row + 1);
        partColour(cr, i, 0.8);
        cairo_rectangle(cr, x, y - 9, 9, 9);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        std::string text = std::to_string(i + 1) + "  " + parts[i].name + " (" + sawingName(parts[i].placed.sawing) + ")";
        cairo_text_extents_t e;
        cairo_text_extents(cr, text.c_str(), &e);
        while (text.size() > 4 && e.width > kLegendColumnPx - 18) {  // a long name shortened to its column
            text = text.substr(0, text.size() - 2) + "…";
            cairo_text_extents(cr, text.c_str(), &e);
        }
        cairo_move_to(cr, x + 13, y);
        cairo_show_text(cr, text.c_str());
    }
}

/// Each part's box on the end face as seen from above, numbered as in the legend.
void drawPartsOnFace(cairo_t* cr, const std::vector<LayoutPart>& parts, const Page& page) {
    for (size_t i = 0; i < parts.size(); ++i) {
        std::vector<P2> endPts;
        for (const Vec3d& q : cornersInLog(parts[i].placed)) endPts.push_back(page.face(q.x, q.z));
        const std::vector<P2> h = hull(endPts);
        for (size_t k = 0; k < h.size(); ++k) k == 0 ? cairo_move_to(cr, h[k].x, h[k].y) : cairo_line_to(cr, h[k].x, h[k].y);
        cairo_close_path(cr);
        partColour(cr, i, 0.45);
        cairo_fill_preserve(cr);
        partColour(cr, i, 1.0);
        cairo_set_line_width(cr, 1.5);
        cairo_stroke(cr);
    }
    // The numbers of the legend, after every box (none hidden under another's), kept apart.
    std::vector<Rect> taken;
    for (size_t i = 0; i < parts.size(); ++i) {
        const Vec3d m = parts[i].placed.placement.toLog(parts[i].placed.box.centre);
        const P2 e = page.face(m.x, m.z);
        label(cr, e.x, e.y, std::to_string(i + 1), 12, taken);
    }
}

/// A scale bar of 100 mm under the end face.
void drawScaleBar(cairo_t* cr, const Page& page) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 2);
    const P2 b0{Page::margin, kHeightPx - 20.0};
    cairo_move_to(cr, b0.x, b0.y);
    cairo_line_to(cr, b0.x + 100 * page.s, b0.y);
    cairo_stroke(cr);
    cairo_set_font_size(cr, 12);
    cairo_move_to(cr, b0.x + 100 * page.s + 8, b0.y + 4);
    cairo_show_text(cr, "100 mm");
}

void draw(cairo_t* cr, const WoodField& field, const std::vector<LayoutPart>& parts) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    const Page page(field.maxRadius());
    drawTitle(cr, field, parts.size());
    drawEndFace(cr, field, page);
    drawSideView(cr, field, parts, page);
    drawPartsOnFace(cr, parts, page);
    drawScaleBar(cr, page);
}

}  // namespace

void checkLayoutPath(const std::string& path) { canvasFormat(path, option("CutOptions::layout") + " "); }

void writeLayout(const std::string& path, const WoodField& field, const std::vector<LayoutPart>& parts,
                 const std::string& formatOf) {
    writeCanvas(path, canvasFormat(formatOf.empty() ? path : formatOf, option("CutOptions::layout") + " "), kWidthPx,
                kHeightPx, [&](cairo_t* cr) { draw(cr, field, parts); });
}

}  // namespace xylo
