// Rendered frames and their PNG form (stb_image / stb_image_write from Debian's libstb). Every
// file is written through writeFileAtomic, so an interrupted render never leaves half an image.

#include <adf/trace/image.h>

#include <adf/core/error.h>
#include <adf/io/adf_file.h>

#include <stb_image.h>
#include <stb_image_write.h>

#include <limits>

namespace adf::render {

void Image::resize(int w, int h) {
    width = w;
    height = h;
    const std::size_t n = pixelCount();
    rgba.assign(n * 4, 0);
    depth.assign(n, std::numeric_limits<float>::infinity());
    normal.assign(n * 3, 0.f);
    level.assign(n, -1);
    iterations.assign(n, 0);
}

void Image::reshape(int w, int h) {
    width = w;
    height = h;
    const std::size_t n = pixelCount();
    rgba.resize(n * 4);
    depth.resize(n);
    normal.resize(n * 3);
    level.resize(n);
    iterations.resize(n);
}

void writePng(const std::vector<std::uint8_t>& rgba, int width, int height,
              const std::string& path) {
    if (width <= 0 || height <= 0 || rgba.size() != std::size_t(width) * std::size_t(height) * 4)
        throw InputError("writePng: " + path + ": the image is empty or its size is inconsistent");
    std::vector<std::uint8_t> bytes;
    auto sink = [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<std::uint8_t>*>(context);
        const auto* p = static_cast<const std::uint8_t*>(data);
        out->insert(out->end(), p, p + size);
    };
    if (!stbi_write_png_to_func(sink, &bytes, width, height, 4, rgba.data(), width * 4))
        throw IoError("writePng: cannot encode " + path);
    writeFileAtomic(path, bytes);
}

void writePng(const Image& image, const std::string& path) {
    writePng(image.rgba, image.width, image.height, path);
}

Image readPng(const std::string& path) {
    int w = 0, h = 0, channels = 0;
    unsigned char* data = stbi_load(path.c_str(), &w, &h, &channels, 4);
    if (!data) {
        const char* why = stbi_failure_reason();
        throw IoError("readPng: cannot read " + path + ": " + (why ? why : "unknown error"));
    }
    Image image;
    image.width = w;
    image.height = h;
    image.rgba.assign(data, data + std::size_t(w) * std::size_t(h) * 4);
    stbi_image_free(data);
    return image;
}

} // namespace adf::render
