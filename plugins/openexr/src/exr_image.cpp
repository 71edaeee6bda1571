// EXR output of the ray caster: colour plus every AOV as its own channel, so a render can be
// inspected in any EXR tool. Written through AtomicFile: a failed write leaves nothing behind.

#include <adf/openexr/exr_image.h>

#include <adf/core/error.h>
#include <adf/io/atomic_file.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <half.h>

#include <algorithm>
#include <cmath>
#include <exception>

namespace adf::openexr {

namespace {

const char* const kFloatChannels[] = {"Z", "N.X", "N.Y", "N.Z", "level", "iterations"};

} // namespace

void writeExr(const render::Image& image, const std::string& path) {
    const std::size_t n = image.pixelCount();
    if (n == 0 || image.rgba.size() != 4 * n || image.depth.size() != n ||
        image.normal.size() != 3 * n || image.level.size() != n || image.iterations.size() != n)
        throw InputError("writeExr: " + path +
                         ": the image is empty or its arrays are inconsistent");
    const int w = image.width, h = image.height;
    std::vector<half> rgba(4 * n);
    for (std::size_t i = 0; i < 4 * n; ++i) rgba[i] = half(float(image.rgba[i]) / 255.f);
    std::vector<float> level(n), iterations(n);
    for (std::size_t i = 0; i < n; ++i) {
        level[i] = float(image.level[i]);
        iterations[i] = float(image.iterations[i]);
    }
    AtomicFile file(path);
    try {
        Imf::Header header(w, h);
        header.compression() = Imf::ZIP_COMPRESSION;
        for (const char* c : {"R", "G", "B", "A"})
            header.channels().insert(c, Imf::Channel(Imf::HALF));
        for (const char* c : kFloatChannels) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
        Imf::FrameBuffer fb;
        const std::size_t hs = sizeof(half), fs = sizeof(float);
        const char* names[4] = {"R", "G", "B", "A"};
        for (int k = 0; k < 4; ++k)
            fb.insert(names[k], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(rgba.data() + k),
                                           4 * hs, 4 * hs * std::size_t(w)));
        auto* depth = const_cast<float*>(image.depth.data());
        auto* normal = const_cast<float*>(image.normal.data());
        fb.insert("Z",
                  Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(depth), fs, fs * std::size_t(w)));
        const char* axes[3] = {"N.X", "N.Y", "N.Z"};
        for (int k = 0; k < 3; ++k)
            fb.insert(axes[k], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(normal + k), 3 * fs,
                                          3 * fs * std::size_t(w)));
        fb.insert("level", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(level.data()), fs,
                                      fs * std::size_t(w)));
        fb.insert("iterations", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(iterations.data()),
                                           fs, fs * std::size_t(w)));
        Imf::OutputFile out(file.tempPath().c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(h);
    } catch (const std::exception& e) {
        throw IoError("writeExr: cannot write " + path + ": " + e.what());
    }
    file.commit();
}

std::vector<std::string> exrChannels(const std::string& path) {
    try {
        Imf::InputFile in(path.c_str());
        std::vector<std::string> names;
        for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it)
            names.emplace_back(it.name());
        return names;
    } catch (const std::exception& e) {
        throw IoError("exrChannels: cannot read " + path + ": " + e.what());
    }
}

render::Image readExr(const std::string& path) {
    render::Image image;
    try {
        Imf::InputFile in(path.c_str());
        const auto dw = in.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        for (const char* c : {"R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "level", "iterations"})
            if (!in.header().channels().findChannel(c))
                throw FormatError("readExr: " + path + " has no channel '" + c + "'");
        image.resize(w, h);
        const std::size_t n = image.pixelCount();
        std::vector<half> rgba(4 * n);
        std::vector<float> level(n), iterations(n);
        const std::size_t hs = sizeof(half), fs = sizeof(float);
        // Slices are addressed from the data window's origin.
        const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.y) * w + dw.min.x;
        Imf::FrameBuffer fb;
        const char* names[4] = {"R", "G", "B", "A"};
        for (int k = 0; k < 4; ++k)
            fb.insert(names[k],
                      Imf::Slice(Imf::HALF, reinterpret_cast<char*>(rgba.data() - 4 * origin + k),
                                 4 * hs, 4 * hs * std::size_t(w)));
        fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(image.depth.data() - origin),
                                  fs, fs * std::size_t(w)));
        const char* axes[3] = {"N.X", "N.Y", "N.Z"};
        for (int k = 0; k < 3; ++k)
            fb.insert(axes[k],
                      Imf::Slice(Imf::FLOAT,
                                 reinterpret_cast<char*>(image.normal.data() - 3 * origin + k),
                                 3 * fs, 3 * fs * std::size_t(w)));
        fb.insert("level", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(level.data() - origin),
                                      fs, fs * std::size_t(w)));
        fb.insert("iterations",
                  Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(iterations.data() - origin), fs,
                             fs * std::size_t(w)));
        in.setFrameBuffer(fb);
        in.readPixels(dw.min.y, dw.max.y);
        for (std::size_t i = 0; i < 4 * n; ++i)
            image.rgba[i] = std::uint8_t(std::clamp(float(rgba[i]), 0.f, 1.f) * 255.f + 0.5f);
        for (std::size_t i = 0; i < n; ++i) {
            image.level[i] = std::int32_t(std::lround(level[i]));
            image.iterations[i] = std::int32_t(std::lround(iterations[i]));
        }
    } catch (const FormatError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError("readExr: cannot read " + path + ": " + e.what());
    }
    return image;
}

} // namespace adf::openexr
