// One canvas for xylo's pictures drawn with cairo (fit charts, cutting layouts): the format by the
// file's extension, a drawing callback, and the file written whole — PNG (8-bit RGB) or SVG (px
// units, the picture's text also as <title> and <desc>, cairo's process-wide surface ids numbered
// 1, 2, … so that the same drawing gives the same bytes whatever the process drew before).
#pragma once

#include <functional>
#include <string>

typedef struct _cairo cairo_t;

namespace xylo {

enum class CanvasFormat { Png, Svg };

/// The format `path`'s extension names (.png or .svg, any case); otherwise InputError
/// "`what`PATH: expected a .png or .svg file" (`what` e.g. "layout "; may be empty). Does not
/// touch the file system.
CanvasFormat canvasFormat(const std::string& path, const std::string& what = "");

/// What an SVG says of itself besides its drawing (cairo writes text as outlines nothing can search).
struct SvgText {
    std::string title;  ///< <title>, when not empty
    std::string desc;   ///< <desc>, when not empty
};

/// Calls `draw` on a blank canvas of widthPx × heightPx (transparent in SVG, black in PNG: `draw`
/// paints its own background) and writes it to `path` in `format`, atomically: nothing appears
/// unless the whole file was written. RuntimeError naming `path` when cairo fails or the file
/// cannot be written.
void writeCanvas(const std::string& path, CanvasFormat format, int widthPx, int heightPx,
                 const std::function<void(cairo_t*)>& draw, const SvgText& text = {});

/// `s` with &, <, > and " as XML entities.
std::string xmlEscape(const std::string& s);

}  // namespace xylo
