// sRGB encoding and libpng I/O; libpng's longjmp errors are confined to frames with no C++ objects.
#include "xylo/image/png.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include <png.h>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"

namespace xylo {

namespace fs = std::filesystem;

namespace {

uint8_t encodeSrgb(float linear) {
    // !(x > 0) also catches NaN.
    const double c = !(linear > 0.0f) ? 0.0 : std::min(1.0, static_cast<double>(linear));
    const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
    return static_cast<uint8_t>(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
}

// libpng reports errors by longjmp to the setjmp in the frame that called it. Everything below
// that setjmp is plain C: POD state, raw pointers, no destructors, so the jump skips nothing.
// Messages and buffers live in this struct, not in locals, so they survive the jump intact.
struct PngState {
    char message[256];
    FILE* fp;
    const uint8_t* rgbIn;  // writing
    std::vector<uint8_t>* memOut;  // writing to memory instead of fp (encodePng)
    bool srgb;             // writing: an sRGB chunk (colour), or none (data)
    uint8_t* rgbOut;       // reading: malloc'd, owned by the caller after success
    png_uint_32 width, height;
    uint64_t fileBytes;    // reading: the file's size, to weigh the header's claim against
};

constexpr png_uint_32 kMaxSidePx = 32768;

void onPngError(png_structp png, png_const_charp message) {
    auto* state = static_cast<PngState*>(png_get_error_ptr(png));
    std::snprintf(state->message, sizeof state->message, "%s", message ? message : "libpng error");
    png_longjmp(png, 1);
}

// Warnings (benign chunk problems) are not worth a line on the user's terminal.
void onPngWarning(png_structp, png_const_charp) {}

void appendBytes(png_structp png, png_bytep data, png_size_t length) {
    auto* st = static_cast<PngState*>(png_get_io_ptr(png));
    st->memOut->insert(st->memOut->end(), data, data + length);
}
void flushNothing(png_structp) {}

void writeRows(png_structp png, png_infop info, PngState* st) {
    if (st->memOut) png_set_write_fn(png, st, appendBytes, flushNothing);
    else png_init_io(png, st->fp);
    png_set_IHDR(png, info, st->width, st->height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    // zlib's fastest level with the Up filter: a part's 5903 x 8192 texture in 1.5 s and 34.5 MB,
    // against 8.3 s and 32.4 MB at libpng's default (level 6, every filter tried on each row).
    png_set_compression_level(png, 1);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
    if (st->srgb) png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    const size_t rowBytes = static_cast<size_t>(st->width) * 3;
    for (png_uint_32 y = 0; y < st->height; ++y) png_write_row(png, st->rgbIn + rowBytes * y);
    png_write_end(png, info);
}

bool guardedWrite(png_structp png, png_infop info, PngState* st) {
    if (setjmp(png_jmpbuf(png))) return false;
    writeRows(png, info, st);
    return true;
}

bool writePngFile(PngState* st) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, st, onPngError, onPngWarning);
    if (!png) {
        std::snprintf(st->message, sizeof st->message, "cannot start libpng");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    const bool ok = info && guardedWrite(png, info, st);
    if (!info) std::snprintf(st->message, sizeof st->message, "cannot start libpng");
    png_destroy_write_struct(&png, &info);
    return ok;
}

void readRows(png_structp png, png_infop info, PngState* st) {
    png_init_io(png, st->fp);
    png_set_sig_bytes(png, 8);
    png_set_user_limits(png, kMaxSidePx, kMaxSidePx);
    png_read_info(png, info);
    // Any layout to 8-bit RGB: expand palette / low-bit grey / tRNS, 16 → 8 bits with rounding,
    // drop alpha, grey → RGB.
    png_set_expand(png);
    png_set_scale_16(png);
    png_set_strip_alpha(png);
    png_set_gray_to_rgb(png);
    const int passes = png_set_interlace_handling(png);
    png_read_update_info(png, info);
    if (png_get_channels(png, info) != 3 || png_get_bit_depth(png, info) != 8)
        png_error(png, "unexpected pixel layout after conversion to 8-bit RGB");
    st->width = png_get_image_width(png, info);
    st->height = png_get_image_height(png, info);
    const size_t rowBytes = static_cast<size_t>(st->width) * 3;
    if (png_get_rowbytes(png, info) != rowBytes) png_error(png, "unexpected row size");
    // zlib inflates at most ~1032 bytes per byte: a header that asks for more pixels than the
    // file could ever hold is damaged (and would have us allocate gigabytes for it).
    if (rowBytes * st->height > std::max<uint64_t>(uint64_t(64) << 20, 1100 * st->fileBytes))
        png_error(png, "damaged: its header asks for more pixels than the file can hold");
    st->rgbOut = static_cast<uint8_t*>(std::malloc(rowBytes * st->height));
    if (!st->rgbOut) png_error(png, "out of memory");
    // With interlace handling each pass refines the same rows in place.
    for (int pass = 0; pass < passes; ++pass)
        for (png_uint_32 y = 0; y < st->height; ++y) png_read_row(png, st->rgbOut + rowBytes * y, nullptr);
    png_read_end(png, nullptr);
}

bool guardedRead(png_structp png, png_infop info, PngState* st) {
    if (setjmp(png_jmpbuf(png))) return false;
    readRows(png, info, st);
    return true;
}

bool readPngFile(PngState* st) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, st, onPngError, onPngWarning);
    if (!png) {
        std::snprintf(st->message, sizeof st->message, "cannot start libpng");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    const bool ok = info && guardedRead(png, info, st);
    if (!info) std::snprintf(st->message, sizeof st->message, "cannot start libpng");
    png_destroy_read_struct(&png, &info, nullptr);
    if (!ok) {
        std::free(st->rgbOut);
        st->rgbOut = nullptr;
    }
    return ok;
}

}  // namespace

std::vector<uint8_t> toSrgb8(const float* r, const float* g, const float* b, int width, int height) {
    if (width < 1 || height < 1) return {};
    const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
    std::vector<uint8_t> rgb(n * 3);
    for (size_t i = 0; i < n; ++i) {
        rgb[3 * i + 0] = encodeSrgb(r[i]);
        rgb[3 * i + 1] = encodeSrgb(g[i]);
        rgb[3 * i + 2] = encodeSrgb(b[i]);
    }
    return rgb;
}

void writePng(const std::string& path, int width, int height, const uint8_t* rgb) {
    if (width < 1 || height < 1)
        throw InputError(path + ": cannot write an empty PNG (" + std::to_string(width) + "x" +
                         std::to_string(height) + " pixels)");
    if (!rgb) throw InputError(path + ": no pixels to write");
    AtomicFile file(path);
    PngState st{};
    st.fp = std::fopen(file.tempPath().c_str(), "wb");
    if (!st.fp) throw RuntimeError(path + ": cannot create the PNG file: " + std::strerror(errno));
    st.rgbIn = rgb;
    st.srgb = true;
    st.width = static_cast<png_uint_32>(width);
    st.height = static_cast<png_uint_32>(height);
    const bool ok = writePngFile(&st);
    const bool streamOk = !std::ferror(st.fp);
    const bool closed = std::fclose(st.fp) == 0;
    if (!ok) throw RuntimeError(path + ": cannot write the PNG file: " + st.message);
    if (!streamOk || !closed) throw RuntimeError(path + ": cannot write the PNG file: " + std::strerror(errno));
    file.commit();
}

std::vector<uint8_t> encodePng(int width, int height, const uint8_t* rgb, bool srgb) {
    if (width < 1 || height < 1 || !rgb) throw std::invalid_argument("encodePng: no pixels");
    std::vector<uint8_t> out;
    PngState st{};
    st.memOut = &out;
    st.rgbIn = rgb;
    st.srgb = srgb;
    st.width = static_cast<png_uint_32>(width);
    st.height = static_cast<png_uint_32>(height);
    if (!writePngFile(&st)) throw RuntimeError(std::string("cannot encode a PNG: ") + st.message);
    return out;
}

std::vector<uint8_t> readPng(const std::string& path, int& width, int& height) {
    checkReadable(path);
    PngState st{};
    std::error_code ec;
    st.fileBytes = std::filesystem::file_size(path, ec);
    st.fp = std::fopen(path.c_str(), "rb");
    if (!st.fp) throw InputError(path + ": cannot open: " + std::strerror(errno));
    png_byte signature[8] = {};
    if (std::fread(signature, 1, 8, st.fp) != 8 || png_sig_cmp(signature, 0, 8) != 0) {
        std::fclose(st.fp);
        throw InputError(path + ": not a PNG file (no PNG signature)");
    }
    const bool ok = readPngFile(&st);
    std::fclose(st.fp);
    if (!ok) {
        // libpng's own word for a short fread.
        if (std::strcmp(st.message, "Read Error") == 0)
            throw InputError(path + ": not a readable PNG file (it ends early: truncated)");
        throw InputError(path + ": not a readable PNG file (" + st.message + ")");
    }
    const std::unique_ptr<uint8_t, void (*)(void*)> owner(st.rgbOut, &std::free);
    const size_t bytes = static_cast<size_t>(st.width) * st.height * 3;
    std::vector<uint8_t> rgb(st.rgbOut, st.rgbOut + bytes);
    width = static_cast<int>(st.width);
    height = static_cast<int>(st.height);
    return rgb;
}

}  // namespace xylo
