// Pictures of a fit: measured points, the fitted curve and the residuals, drawn with cairo to PNG or SVG.
#pragma once

#include <string>
#include <vector>

namespace xylo {

/// Values to draw, in the caller's data units; x[i] pairs with y[i]. Points whose x or y is not
/// finite (NaN, ±inf) or beyond ±1e300 are skipped; a curve is broken there into separate polylines.
struct PlotSeries {
    std::vector<double> x, y;
};

/// Everything one fit picture shows. Any series may be empty; labels may be empty (not drawn).
/// Text is UTF-8 (e.g. "grain slope tan α").
struct FitPlot {
    std::string title;          ///< above the main panel
    std::string xLabel;         ///< below the residual panel, e.g. "y (mm)"
    std::string yLabel;         ///< left of the main panel, e.g. "grain slope tan α"
    std::string residualLabel;  ///< left of the residual panel, e.g. "residual"
    PlotSeries points;          ///< measured points used by the fit (inliers): filled markers
    PlotSeries outliers;        ///< rejected points: hollow grey markers, main panel only
    PlotSeries curve;           ///< the fitted model, densely sampled: a polyline in x order as given
    PlotSeries residuals;       ///< residual of each inlier at its x: markers in the residual panel
    std::vector<std::string> notes;  ///< a few lines in a box (the parameters ± errors)
};

/// Checks, before any work, that `path` names a plot format writeFitPlot knows: its extension is
/// .png or .svg (case-insensitive). Throws InputError naming the path and the accepted extensions.
/// Does not touch the file system.
void checkPlotPath(const std::string& path);

/// Draws `plot` and writes it to `path`, atomically (AtomicFile): nothing appears at `path` unless
/// the whole file was written. The format comes from the extension: .png (8-bit RGB, white
/// background) or .svg (sizes in px; cairo draws text as glyph outlines, so the title, labels and
/// notes are also written as the SVG's <title> and <desc>).
///
/// Layout: a main panel (points, outliers, curve; about 70 % of the height) above a residual panel
/// sharing its x axis, with a dashed zero line. Both have frames, ticks at 1, 2 or 5 × 10^k and
/// numeric tick labels. A legend (one row per non-empty series, with counts) and the notes share a
/// box: in a corner of the main panel that covers no data; else in one freed by extending the y
/// range, if the data keep at least 70 % of the panel's height; else in a column right of the panels. Ranges cover all finite values (the
/// residual range symmetric about zero), padded by 5 %; a range of one value is widened
/// around it (by 10 % of its magnitude, or ±1 for 0). Empty data give empty panels with axes
/// 0..1. Text uses cairo's toy font API with the "sans-serif" face (fontconfig; no display
/// needed). The same input gives the same bytes on the same system.
///
/// @param widthPx, heightPx  the picture's size in pixels (SVG: px user units); 320..16384 and
///                           240..16384. Lines and text scale with the smaller of width/1000 and
///                           height/700 (text not below 3/4 of its size at 1000 × 700).
/// Throws InputError for an unknown extension, a size out of range, a series whose x and y differ
/// in length, or a folder that does not exist; RuntimeError if cairo or writing fails. An existing
/// file at `path` is left as it was on any error.
void writeFitPlot(const std::string& path, const FitPlot& plot, int widthPx = 1000, int heightPx = 700);

}  // namespace xylo
