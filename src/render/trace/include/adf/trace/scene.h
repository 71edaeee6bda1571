#pragma once

#include <adf/trace/camera.h>
#include <adf/trace/render_settings.h>

#include <optional>
#include <string>
#include <vector>

namespace adf::render {

/// @brief A scene file: the volumes, camera, image and the effects in use. Only the effects it
/// names are compiled into the ray caster (effectsFor turns the settings into the effect set).
///
/// JSON, every key optional except "volumes"; an unknown key is an error that names it:
/// @code
/// {
///   "volumes": ["a.adf", "b.adf"],          // one, or two for a morph; relative to the scene file
///   "image":   {"width": 512, "height": 512},
///   "camera":  {"view": "iso", "fov": 40}   // or {"eye": [x,y,z], "target": [x,y,z],
///                                           //     "up": [x,y,z], "fov": 40}
///   "light":   {"direction": [x,y,z]}       // world direction towards a directional light;
///                                           // without it the light rides with the camera
///   "effects": {
///     "isovalue": 0.02,                     // offset surface, world units
///     "lod": 5,                             // LOD cap
///     "normals": "smooth" | "cell",
///     "color": "shade" | "level" | "iterations",
///     "morph": {"t": 0.25, "fit": false, "frames": 0}, // needs two volumes
///     "shadows": {"softness": 8},           // or true: soft shadows (not with a morph)
///     "ao": {"samples": 5, "radius": 0}     // or true: ambient occlusion; radius in world
///                                           // units, 0 = 5% of the surface box
///   },
///   "max_iterations": 128,
///   "tolerance": 0                          // world units; 0 = automatic
/// }
/// @endcode
struct Scene {
    std::string name;                   ///< the scene file, for messages
    std::string volumeA;                ///< path of the first ADF (resolved)
    std::optional<std::string> volumeB; ///< path of the second ADF of a morph
    int width = 512, height = 512;
    std::optional<Camera> camera; ///< explicit camera, or
    View view = View::Iso;        ///< the preset fitted to the first volume's surface
    double fovYDegrees = 40.0;
    RenderSettings settings; ///< effects and tracing options (morphT set for a morph)
    bool fitMorph = false;   ///< morph: fit B's surface box onto A's
    int morphFrames = 0;     ///< morph: frames of a sequence (0 = one image at morphT)
};

/// @brief Parse scene JSON @p text; @p name names it in messages and relative volume paths are
/// resolved against @p baseDir.
/// @throw InputError naming the key or value that is wrong (unknown keys, bad types, t outside
///        [0, 1], a morph without two volumes, two volumes without a morph)
[[nodiscard]] Scene parseScene(const std::string& text, const std::string& name,
                               const std::string& baseDir);

/// @brief Read and parse a scene file; checks that every volume file exists.
/// @throw IoError if the scene cannot be read; InputError as parseScene, or naming a missing file
[[nodiscard]] Scene loadScene(const std::string& path);

/// @brief What `adf render` and `adf-view` take on the command line instead of a scene file; the
/// defaults are a scene file's.
struct SceneFlags {
    std::vector<std::string> volumes; ///< one .adf, or two to morph
    int width = 512, height = 512;
    std::string camera;       ///< "eye x,y,z, target x,y,z, up x,y,z, fov" (parseCamera), or
    std::string view = "iso"; ///< a preset fitted to the surface (parseView)
    double fovYDegrees = 40.0;
    std::optional<double> isovalue;
    int lod = -1;
    std::string normals = "smooth", color = "shade";
    int maxIterations = 128;
    double toleranceWorld = 0.0;
    double t = 0.5; ///< morph weight of the second volume
    bool fitMorph = false;
    int morphFrames = 0;
    bool boundsCheck = false;
};

/// @brief The scene that command-line @p flags describe: two volumes make a morph at t.
/// @throw InputError naming the flag that is wrong (no volume, three, a bad view, normal or colour
///        name, t outside [0, 1], frames without a morph, a size that is not positive)
[[nodiscard]] Scene sceneFromFlags(const SceneFlags& flags);

/// @brief The camera of @p scene for an ADF whose surface box is @p surface.
[[nodiscard]] Camera sceneCamera(const Scene& scene, const Box& surface);

} // namespace adf::render
