// Reading and writing float images with named channels and header attributes as OpenEXR files.
#pragma once

#include <string>
#include <vector>

#include "xylo/image/image.h"

namespace xylo {

/// How writeExr stores the channels: 32-bit FLOAT, or 16-bit HALF (11 significant bits: 3 to 4
/// decimal digits, ±65504; OpenEXR rounds each value to nearest).
enum class ExrPixels { Float, Half };

/// Writes every plane of `image` to `path` as a channel (`pixels`: FLOAT or HALF) named exactly as the plane
/// ("R", "fiber.X": OpenEXR's `layer.channel` convention), one scanline file, ZIP compression,
/// data and display window (0, 0)–(width−1, height−1), row 0 at the top (OpenEXR's y down).
/// `attributes` go into the header under their own names ("xylo:plane:origin"): strings as
/// StringAttribute, numbers as DoubleAttribute, vectors as V3dAttribute.
/// Written atomically (AtomicFile): a failure leaves an existing file at `path` untouched.
/// Compression runs on OpenEXR's global thread pool: the first call of writeExr or readExr sizes
/// it to one thread per core unless the program has set a count (Imf::setGlobalThreadCount);
/// the file's bytes are the same for any count.
/// Throws InputError for an empty image (width or height < 1), an empty or duplicate channel
/// name, or an attribute name that is duplicated or is one of OpenEXR's own ("channels",
/// "compression", ...); RuntimeError when the file cannot be written.
void writeExr(const std::string& path, const ImageF& image, const ImageAttributes& attributes,
              ExrPixels pixels = ExrPixels::Float);

/// Reads every channel of the first part of the OpenEXR file at `path` as float (HALF and UINT
/// channels are converted), at the size of its data window (row 0 = the window's top row).
/// OpenEXR stores channels sorted by name, so the planes come back in that sorted order
/// ("B", "G", "R", "fiber.X", ...), not in the order they were written: look them up by name.
/// If `attributes` is given it is cleared and filled with the header's StringAttribute,
/// DoubleAttribute and V3dAttribute entries (other types, e.g. OpenEXR's own float and box
/// attributes, are skipped), in the header's (sorted) order.
/// With `only`, just the channels it names (those the file has) are read and returned.
/// Throws InputError for a missing, non-EXR, truncated or corrupt file, a deep file or
/// subsampled channels, naming the file and the problem.
ImageF readExr(const std::string& path, ImageAttributes* attributes = nullptr,
               const std::vector<std::string>* only = nullptr);

}  // namespace xylo
