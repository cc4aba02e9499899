// One canvas: cairo surfaces written whole as PNG or SVG, the same bytes for the same drawing.
#include "xylo/plot/canvas.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>
#include <vector>

#include <cairo-svg.h>
#include <cairo.h>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"

namespace xylo {

namespace {

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using ContextPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

void checkCairo(cairo_status_t status, const std::string& path, const char* what) {
    if (status != CAIRO_STATUS_SUCCESS)
        throw RuntimeError(path + ": cannot " + what + ": " + cairo_status_to_string(status));
}

cairo_status_t appendToString(void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
}

/// Numbers cairo's surface ids ("surface749": a process-wide counter) 1, 2, ... in order of first
/// appearance, so the same drawing gives the same bytes whatever was drawn before it.
std::string renumberSurfaceIds(const std::string& svg) {
    static const std::string kWord = "surface";
    std::vector<std::string> seen;
    std::string out;
    size_t pos = 0;
    for (;;) {
        const size_t at = svg.find(kWord, pos);
        if (at == std::string::npos) break;
        size_t end = at + kWord.size();
        while (end < svg.size() && std::isdigit(static_cast<unsigned char>(svg[end]))) ++end;
        const bool isId = end > at + kWord.size() && at > 0 && (svg[at - 1] == '"' || svg[at - 1] == '#');
        out.append(svg, pos, at + kWord.size() - pos);
        if (isId) {
            const std::string digits = svg.substr(at + kWord.size(), end - at - kWord.size());
            size_t index = std::find(seen.begin(), seen.end(), digits) - seen.begin();
            if (index == seen.size()) seen.push_back(digits);
            out += std::to_string(index + 1);
            pos = end;
        } else {
            pos = at + kWord.size();
        }
    }
    out.append(svg, pos, std::string::npos);
    return out;
}

void writeSvg(const std::string& path, int widthPx, int heightPx, const std::function<void(cairo_t*)>& draw,
              const SvgText& text) {
    std::string svg;
    {
        SurfacePtr surface(cairo_svg_surface_create_for_stream(appendToString, &svg, widthPx, heightPx),
                           &cairo_surface_destroy);
        checkCairo(cairo_surface_status(surface.get()), path, "start an SVG drawing");
        cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PX);
        ContextPtr cr(cairo_create(surface.get()), &cairo_destroy);
        draw(cr.get());
        checkCairo(cairo_status(cr.get()), path, "draw the picture");
        cairo_surface_finish(surface.get());
        checkCairo(cairo_surface_status(surface.get()), path, "finish the SVG drawing");
    }
    std::string meta;
    if (!text.title.empty()) meta += "\n<title>" + xmlEscape(text.title) + "</title>";
    if (!text.desc.empty()) meta += "\n<desc>" + xmlEscape(text.desc) + "</desc>";
    if (!meta.empty()) {
        const size_t svgTag = svg.find("<svg");
        const size_t tagEnd = svgTag == std::string::npos ? svgTag : svg.find('>', svgTag);
        if (tagEnd == std::string::npos) throw RuntimeError(path + ": cairo wrote no <svg> element");
        svg.insert(tagEnd + 1, meta);
    }
    writeFileAtomic(path, renumberSurfaceIds(svg));
}

void writePng(const std::string& path, int widthPx, int heightPx, const std::function<void(cairo_t*)>& draw) {
    SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, widthPx, heightPx), &cairo_surface_destroy);
    checkCairo(cairo_surface_status(surface.get()), path, "allocate the picture");
    {
        ContextPtr cr(cairo_create(surface.get()), &cairo_destroy);
        draw(cr.get());
        checkCairo(cairo_status(cr.get()), path, "draw the picture");
    }
    cairo_surface_flush(surface.get());
    AtomicFile file(path);
    checkCairo(cairo_surface_write_to_png(surface.get(), file.tempPath().c_str()), path, "write the PNG file");
    file.commit();
}

}  // namespace

CanvasFormat canvasFormat(const std::string& path, const std::string& what) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".png") return CanvasFormat::Png;
    if (ext == ".svg") return CanvasFormat::Svg;
    throw InputError(what + path + ": expected a .png or .svg file");
}

void writeCanvas(const std::string& path, CanvasFormat format, int widthPx, int heightPx,
                 const std::function<void(cairo_t*)>& draw, const SvgText& text) {
    if (format == CanvasFormat::Png) writePng(path, widthPx, heightPx, draw);
    else writeSvg(path, widthPx, heightPx, draw, text);
}

std::string xmlEscape(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        default: out += c;
        }
    }
    return out;
}

}  // namespace xylo
