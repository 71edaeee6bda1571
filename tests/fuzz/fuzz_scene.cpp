// libFuzzer harness of the scene parser: any text must parse or throw InputError; a parsed scene
// must give a camera.

#include <adf/core/error.h>
#include <adf/core/types.h>
#include <adf/trace/scene.h>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const adf::render::Scene scene = adf::render::parseScene(text, "fuzz.json", "/fuzz");
        adf::Box surface;
        surface.min = adf::Vec3(-1.0);
        surface.max = adf::Vec3(1.0);
        (void)adf::render::sceneCamera(scene, surface);
    } catch (const adf::InputError&) {
    }
    return 0;
}
