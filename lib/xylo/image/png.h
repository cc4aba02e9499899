// 8-bit sRGB pictures: linear RGB to sRGB bytes, and PNG files written and read with libpng.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace xylo {

/// Linear RGB planes to interleaved 8-bit sRGB (R, G, B per pixel, row-major, row 0 at the top).
/// `r`, `g`, `b`: width·height linear values each (1 = white), same layout; each value is clamped
/// to [0, 1] (NaN counts as 0), encoded with the standard sRGB transfer function (IEC 61966-2-1:
/// 12.92·c up to 0.0031308, 1.055·c^(1/2.4) − 0.055 above) and rounded to the nearest of 0..255.
/// Returns width·height·3 bytes; empty for width or height < 1.
std::vector<uint8_t> toSrgb8(const float* r, const float* g, const float* b, int width, int height);

/// Writes an 8-bit RGB PNG (with an sRGB chunk) to `path`, atomically (AtomicFile).
/// `rgb`: width·height·3 bytes, interleaved R, G, B, row-major, row 0 at the top.
/// Throws InputError for width or height < 1 or a null `rgb`; RuntimeError if writing fails.
void writePng(const std::string& path, int width, int height, const uint8_t* rgb);

/// The PNG file's bytes in memory (a glTF's embedded image): `srgb` marks it sRGB (colour);
/// false writes no colour-space chunk (data: directions, masks). RuntimeError if libpng fails.
std::vector<uint8_t> encodePng(int width, int height, const uint8_t* rgb, bool srgb);

/// Reads any PNG (grey, palette, RGB, with or without alpha, 1 to 16 bits, interlaced or not)
/// as 8-bit RGB, interleaved, row 0 at the top; sets `width` and `height` in pixels.
/// libpng's transforms do the conversion: palette and low-bit grey are expanded, 16-bit samples
/// are scaled to 8 bits (rounded), grey is copied to R, G and B, and alpha is dropped (not
/// composited). No gamma correction: the stored values are returned as they are.
/// Throws InputError for a missing, non-PNG, truncated or corrupt file, or one wider or taller
/// than 32768 pixels; `width` and `height` are then left unspecified.
std::vector<uint8_t> readPng(const std::string& path, int& width, int& height);

}  // namespace xylo
