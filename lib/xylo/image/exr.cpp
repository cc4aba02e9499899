// OpenEXR I/O of ImageF: FLOAT channels, ZIP, string/double/V3d header attributes.
#include "xylo/image/exr.h"

#include <algorithm>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include <ImfChannelList.h>
#include <ImfDoubleAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfTestFile.h>
#include <ImfThreading.h>
#include <ImfVecAttribute.h>
#include <Imath/half.h>
#include <openexr.h>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"

namespace xylo {

namespace fs = std::filesystem;

namespace {

// OpenEXR's messages can quote long paths or internal state; keep ours to one readable line.
std::string shortMessage(const char* what) {
    std::string s = what ? what : "unknown error";
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    constexpr size_t kMax = 300;
    if (s.size() > kMax) s = s.substr(0, kMax) + "...";
    return s;
}

// A reading limit well above any slice xylo makes, so that a corrupt header cannot make us
// allocate terabytes before OpenEXR notices the file is short.
constexpr uint64_t kMaxFloats = uint64_t(1) << 32;

// OpenEXR compresses chunks on its own global thread pool, which is empty unless someone sizes
// it. A 2048² slice of 20 FLOAT channels takes ~10 s to write on one thread (ZIP, measured), so
// give the pool one thread per core, once, unless the program already chose a count. The bytes
// written do not depend on it: every chunk is compressed on its own and written in order.
void startExrThreads() {
    static std::once_flag once;
    std::call_once(once, [] {
        if (Imf::globalThreadCount() == 0)
            Imf::setGlobalThreadCount(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    });
}

// A header's size is only a claim: a few damaged bytes of it can ask for gigabytes that the
// file's pixel data could never fill (fuzz_image found a 3.6 kB file asking for 2 GB, which
// Imf::InputFile's constructor alone spends seconds allocating for). OpenEXR's core API reads
// the header without allocating for it; OpenEXR's codecs compress a real image a few times, a
// flat one a few hundred: beyond 1024 bytes of floats per byte of file (and 64 MB) the claim is
// not believed. Files the core cannot read go on to Imf::InputFile, whose message names why.
void requirePlausibleSize(const std::string& path) {
    exr_context_t ctxt = nullptr;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = [](exr_const_context_t, exr_result_t, const char*) {};  // Imf says it
    // A header the core reader refuses is refused here: Imf::InputFile would read on and
    // allocate what its damaged attribute sizes claim (fuzz_image: a 2.9 kB file whose string
    // attribute claims 1.9 GB, which Imf resized a string to).
    if (const exr_result_t rv = exr_start_read(&ctxt, path.c_str(), &init); rv != EXR_ERR_SUCCESS) {
        exr_finish(&ctxt);
        throw InputError(path + ": damaged OpenEXR file: its header does not read (" +
                         exr_get_default_error_message(rv) + ")");
    }
    exr_attr_box2i_t dw{};
    const exr_attr_chlist_t* channels = nullptr;
    const bool known = exr_get_data_window(ctxt, 0, &dw) == EXR_ERR_SUCCESS &&
                       exr_get_channels(ctxt, 0, &channels) == EXR_ERR_SUCCESS && channels;
    const int count = known ? channels->num_channels : 0;
    exr_finish(&ctxt);
    if (!known) return;
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    if (w < 1 || h < 1) return;  // Imf's "invalid data window" below
    std::error_code ec;
    const uint64_t fileBytes = fs::file_size(path, ec);
    const double floatBytes = 4.0 * double(count) * double(w) * double(h);
    if (floatBytes > std::max(double(uint64_t(64) << 20), 1024.0 * double(fileBytes)))
        throw InputError(path + ": damaged OpenEXR file: its header asks for " + std::to_string(w) + "x" +
                         std::to_string(h) + " pixels of " + std::to_string(count) + " channels (" +
                         formatBytes(floatBytes) + ") from a file of " + formatBytes(double(fileBytes)));
}

/// Imf::Header::readFrom believes each attribute's declared size and allocates it before reading
/// (fuzz_image, in CI: a 5.4 kB file whose string attribute declares 1.9 GB, behind an attribute
/// name longer than OpenEXR's 31 bytes, which the core reader let through). The header's layout is
/// OpenEXR's file format: after the magic number and version, attributes of name\0 type\0 size
/// (int32, little-endian) value, until an empty name; a multi-part file has one such header per
/// part, then an empty one. Every declared size must fit in what is left of the file.
void requireAttributesFit(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::error_code ec;
    const uint64_t fileBytes = fs::file_size(path, ec);
    if (!in || ec) return;  // Imf says why
    char head[8];
    if (!in.read(head, 8)) return;
    const uint32_t flags = static_cast<uint8_t>(head[5]) | static_cast<uint32_t>(static_cast<uint8_t>(head[6])) << 8 |
                           static_cast<uint32_t>(static_cast<uint8_t>(head[7])) << 16;
    const bool multipart = flags & 0x10;  // bit 12 of the version field
    auto readString = [&](std::string& out) {
        out.clear();
        for (char c; in.get(c);) {
            if (c == '\0') return true;
            if (out.size() >= 255) return false;
            out += c;
        }
        return false;
    };
    for (int part = 0;; ++part) {
        std::string name, type;
        bool any = false;
        for (;;) {
            if (!readString(name)) return;  // truncated: Imf says so
            if (name.empty()) break;
            any = true;
            if (!readString(type)) return;
            unsigned char size[4];
            if (!in.read(reinterpret_cast<char*>(size), 4)) return;
            const int64_t bytes = int64_t(int32_t(uint32_t(size[0]) | uint32_t(size[1]) << 8 | uint32_t(size[2]) << 16 |
                                                  uint32_t(size[3]) << 24));
            const int64_t left = int64_t(fileBytes) - int64_t(in.tellg());
            if (bytes < 0 || bytes > left)
                throw InputError(path + ": damaged OpenEXR file: its header attribute '" + name.substr(0, 64) +
                                 "' (" + type.substr(0, 32) + ") declares " + std::to_string(bytes) +
                                 " bytes where the file has " + std::to_string(std::max<int64_t>(left, 0)) + " left");
            in.seekg(bytes, std::ios::cur);
        }
        if (!multipart || !any) return;
    }
}

}  // namespace

void writeExr(const std::string& path, const ImageF& image, const ImageAttributes& attributes, ExrPixels pixels) {
    const int w = image.width(), h = image.height();
    if (w < 1 || h < 1)
        throw InputError(path + ": cannot write an empty image (" + std::to_string(w) + "x" + std::to_string(h) +
                         " pixels)");

    Imf::Header header(w, h);
    header.compression() = Imf::ZIP_COMPRESSION;
    header.lineOrder() = Imf::INCREASING_Y;

    std::set<std::string> channelNames;
    Imf::FrameBuffer frameBuffer;
    std::vector<std::vector<Imath::half>> halves;  // HALF channels: the planes rounded (Imath's nearest)
    if (pixels == ExrPixels::Half) halves.reserve(image.planes().size());
    for (const auto& [name, plane] : image.planes()) {
        if (name.empty()) throw InputError(path + ": a channel has an empty name");
        if (!channelNames.insert(name).second) throw InputError(path + ": channel '" + name + "' appears twice");
        if (pixels == ExrPixels::Half) {
            header.channels().insert(name, Imf::Channel(Imf::HALF));
            halves.emplace_back(plane.begin(), plane.end());
            frameBuffer.insert(name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves.back().data()),
                                                sizeof(Imath::half), sizeof(Imath::half) * static_cast<size_t>(w)));
            continue;
        }
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        // The slice only reads; OpenEXR's API takes a non-const pointer.
        frameBuffer.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(plane.data())),
                                            sizeof(float), sizeof(float) * static_cast<size_t>(w)));
    }

    // Names are checked before inserting: Header::insert replaces silently, or throws an
    // obscure TypeExc when the name is one of OpenEXR's predefined attributes.
    std::set<std::string> attributeNames;
    auto checkName = [&](const std::string& name) {
        if (name.empty()) throw InputError(path + ": a header attribute has an empty name");
        // Besides the header's own attributes, the names OpenEXR gives meaning to in tiled,
        // multi-part and deep files.
        static const std::set<std::string> kReserved = {"tiles", "type", "name", "version", "chunkCount",
                                                         "maxSamplesPerPixel", "view", "multiView"};
        if (header.find(name) != header.end() || kReserved.count(name))
            throw InputError(path + ": header attribute '" + name + "' is reserved by OpenEXR");
        if (!attributeNames.insert(name).second)
            throw InputError(path + ": header attribute '" + name + "' appears twice");
    };
    for (const auto& [name, value] : attributes.strings) checkName(name);
    for (const auto& [name, value] : attributes.numbers) checkName(name);
    for (const auto& [name, value] : attributes.vectors) checkName(name);
    for (const auto& [name, value] : attributes.strings) header.insert(name, Imf::StringAttribute(value));
    for (const auto& [name, value] : attributes.numbers) header.insert(name, Imf::DoubleAttribute(value));
    for (const auto& [name, v] : attributes.vectors)
        header.insert(name, Imf::V3dAttribute(Imath::V3d(v[0], v[1], v[2])));

    startExrThreads();
    AtomicFile file(path);
    try {
        // The OutputFile writes its line-offset table and closes in its destructor: it must be
        // gone before commit().
        Imf::OutputFile out(file.tempPath().c_str(), header);
        out.setFrameBuffer(frameBuffer);
        out.writePixels(h);
    } catch (const std::exception& e) {
        throw RuntimeError(path + ": cannot write the EXR file: " + shortMessage(e.what()));
    }
    file.commit();
}

ImageF readExr(const std::string& path, ImageAttributes* attributes, const std::vector<std::string>* only) {
    checkReadable(path);
    bool tiled = false, deep = false;
    if (!Imf::isOpenExrFile(path.c_str(), tiled, deep))
        throw InputError(path + ": not an OpenEXR file (no EXR magic number)");
    if (deep) throw InputError(path + ": a deep OpenEXR file; expected flat (scanline or tiled) images");

    requireAttributesFit(path);
    requirePlausibleSize(path);
    startExrThreads();
    try {
        Imf::InputFile in(path.c_str());
        const Imf::Header& header = in.header();
        const Imath::Box2i dw = header.dataWindow();
        const int64_t w64 = int64_t(dw.max.x) - dw.min.x + 1, h64 = int64_t(dw.max.y) - dw.min.y + 1;
        if (w64 < 1 || h64 < 1 || w64 > std::numeric_limits<int>::max() || h64 > std::numeric_limits<int>::max())
            throw InputError(path + ": invalid data window");
        const Imf::ChannelList& channels = header.channels();
        uint64_t count = 0;
        for (auto it = channels.begin(); it != channels.end(); ++it) {
            if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
                throw InputError(path + ": channel '" + it.name() +
                                 "' is subsampled; only full-resolution channels are read");
            ++count;
        }
        if (count * uint64_t(w64) * uint64_t(h64) > kMaxFloats)
            throw InputError(path + ": implausibly large image (" + std::to_string(w64) + "x" + std::to_string(h64) +
                             " pixels, " + std::to_string(count) + " channels)");
        // A file cut short still opens (OpenEXR rebuilds the offset table); say so plainly.
        if (!in.isComplete()) throw InputError(path + ": truncated OpenEXR file (pixel data is missing)");

        const int w = static_cast<int>(w64), h = static_cast<int>(h64);
        ImageF image(w, h);
        auto wanted = [&](const char* name) {
            return !only || std::find(only->begin(), only->end(), name) != only->end();
        };
        for (auto it = channels.begin(); it != channels.end(); ++it)
            if (wanted(it.name())) image.add(it.name());
        Imf::FrameBuffer frameBuffer;
        for (auto it = channels.begin(); it != channels.end(); ++it)
            if (wanted(it.name())) frameBuffer.insert(it.name(), Imf::Slice::Make(Imf::FLOAT, image.find(it.name()), dw));
        in.setFrameBuffer(frameBuffer);
        in.readPixels(dw.min.y, dw.max.y);

        if (attributes) {
            *attributes = ImageAttributes{};
            for (auto it = header.begin(); it != header.end(); ++it) {
                const Imf::Attribute& a = it.attribute();
                if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&a))
                    attributes->strings.emplace_back(it.name(), s->value());
                else if (const auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&a))
                    attributes->numbers.emplace_back(it.name(), d->value());
                else if (const auto* v = dynamic_cast<const Imf::V3dAttribute*>(&a))
                    attributes->vectors.emplace_back(it.name(),
                                                     std::array<double, 3>{v->value().x, v->value().y, v->value().z});
            }
        }
        return image;
    } catch (const InputError&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw RuntimeError(path + ": out of memory reading the EXR file");
    } catch (const std::exception& e) {
        const std::string what = shortMessage(e.what());
        if (what.find("Early end of file") != std::string::npos)
            throw InputError(path + ": truncated OpenEXR file (" + what + ")");
        throw InputError(path + ": not a readable OpenEXR file (" + what + ")");
    }
}

}  // namespace xylo
