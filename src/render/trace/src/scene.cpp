// Scene files ("simulate only the effects a scene calls for"): a scene names its
// volumes, camera and effects; everything it does not name stays off, so its program has no code
// for it. Read with nlohmann::json; every mistake is reported with the key that holds it.

#include <adf/trace/scene.h>

#include <adf/core/error.h>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace adf::render {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& scene, const std::string& what) {
    throw InputError("scene " + scene + ": " + what);
}

void onlyKeys(const json& object, const std::set<std::string>& allowed, const std::string& scene,
              const std::string& where) {
    if (!object.is_object()) fail(scene, "'" + where + "' must be an object");
    for (auto it = object.begin(); it != object.end(); ++it)
        if (!allowed.count(it.key()))
            fail(scene, "unknown key '" + (where.empty() ? "" : where + ".") + it.key() + "'");
}

double number(const json& v, const std::string& scene, const std::string& key) {
    if (!v.is_number()) fail(scene, "'" + key + "' must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(scene, "'" + key + "' must be finite");
    return x;
}

int integer(const json& v, const std::string& scene, const std::string& key) {
    if (!v.is_number_integer()) fail(scene, "'" + key + "' must be an integer");
    // get<int>() would wrap 4294967297 to 1: out-of-range integers are refused, not truncated.
    const bool fits = v.is_number_unsigned()
                          ? v.get<std::uint64_t>() <= std::uint64_t(INT_MAX)
                          : v.get<std::int64_t>() >= INT_MIN && v.get<std::int64_t>() <= INT_MAX;
    if (!fits) fail(scene, "'" + key + "' is " + v.dump() + "; out of the range of an int");
    return v.get<int>();
}

std::string text(const json& v, const std::string& scene, const std::string& key) {
    if (!v.is_string()) fail(scene, "'" + key + "' must be a string");
    return v.get<std::string>();
}

Vec3 vec3(const json& v, const std::string& scene, const std::string& key) {
    if (!v.is_array() || v.size() != 3) fail(scene, "'" + key + "' must be an array of 3 numbers");
    return {number(v[0], scene, key), number(v[1], scene, key), number(v[2], scene, key)};
}

std::string resolve(const std::string& path, const std::string& baseDir) {
    const std::filesystem::path p(path);
    if (p.is_absolute() || baseDir.empty()) return path;
    return (std::filesystem::path(baseDir) / p).lexically_normal().string();
}

/// `"volumes": ["a.adf", "b.adf"]`: one or two paths, relative to @p baseDir.
void readVolumes(const json& doc, const std::string& name, const std::string& baseDir, Scene& s) {
    if (!doc.contains("volumes")) fail(name, "'volumes' is missing (one or two .adf files)");
    const json& volumes = doc["volumes"];
    if (!volumes.is_array() || volumes.empty() || volumes.size() > 2)
        fail(name, "'volumes' must be an array of one or two .adf paths");
    s.volumeA = resolve(text(volumes[0], name, "volumes[0]"), baseDir);
    if (volumes.size() == 2) s.volumeB = resolve(text(volumes[1], name, "volumes[1]"), baseDir);
}

/// `"image": {"width": 512, "height": 512}`.
void readImage(const json& image, const std::string& name, Scene& s) {
    onlyKeys(image, {"width", "height"}, name, "image");
    if (image.contains("width")) s.width = integer(image["width"], name, "image.width");
    if (image.contains("height")) s.height = integer(image["height"], name, "image.height");
    if (s.width <= 0 || s.height <= 0 || s.width > 16384 || s.height > 16384)
        fail(name, "'image' width and height must be in 1..16384");
}

/// `"camera"`: a preset `view` or an `eye` and `target` (and `up`), with a `fov`.
void readCamera(const json& cam, const std::string& name, Scene& s) {
    onlyKeys(cam, {"view", "fov", "eye", "target", "up"}, name, "camera");
    if (cam.contains("fov")) s.fovYDegrees = number(cam["fov"], name, "camera.fov");
    if (cam.contains("eye") || cam.contains("target")) {
        if (cam.contains("view")) fail(name, "'camera' has both 'view' and 'eye'/'target'");
        if (!cam.contains("eye") || !cam.contains("target"))
            fail(name, "'camera' needs both 'eye' and 'target'");
        Camera c;
        c.eye = vec3(cam["eye"], name, "camera.eye");
        c.target = vec3(cam["target"], name, "camera.target");
        if (cam.contains("up")) c.up = vec3(cam["up"], name, "camera.up");
        c.fovYDegrees = s.fovYDegrees;
        try {
            validateCamera(c);
        } catch (const InputError& e) {
            fail(name, e.what());
        }
        s.camera = c;
    } else if (cam.contains("view")) {
        try {
            s.view = parseView(text(cam["view"], name, "camera.view"));
        } catch (const InputError& e) {
            fail(name, std::string("'camera.view': ") + e.what());
        }
    }
    if (!(s.fovYDegrees > 0.0 && s.fovYDegrees < 180.0))
        fail(name, "'camera.fov' must be in (0, 180) degrees");
}

/// `"light": {"direction": [x, y, z]}`: a directional light.
void readLight(const json& light, const std::string& name, Scene& s) {
    onlyKeys(light, {"direction"}, name, "light");
    if (!light.contains("direction")) fail(name, "'light' needs a 'direction'");
    const Vec3 d = vec3(light["direction"], name, "light.direction");
    if (!(glm::length(d) > 0.0)) fail(name, "'light.direction' must not be zero");
    s.settings.toLight = d;
}

/// `"effects.shadows"`: true, false or `{"softness": k}`.
void readShadows(const json& sh, const std::string& name, Scene& s) {
    SoftShadows shadows;
    if (!sh.is_boolean()) {
        onlyKeys(sh, {"softness"}, name, "effects.shadows");
        if (sh.contains("softness"))
            shadows.softness = number(sh["softness"], name, "effects.shadows.softness");
        if (!(shadows.softness > 0.0 && shadows.softness <= 1000.0))
            fail(name, "'effects.shadows.softness' must be in (0, 1000]");
    }
    if (!sh.is_boolean() || sh.get<bool>()) s.settings.shadows = shadows;
}

/// `"effects.ao"`: true, false or `{"samples": n, "radius": r}`.
void readAmbientOcclusion(const json& a, const std::string& name, Scene& s) {
    AmbientOcclusion ao;
    if (!a.is_boolean()) {
        onlyKeys(a, {"samples", "radius"}, name, "effects.ao");
        if (a.contains("samples")) ao.samples = integer(a["samples"], name, "effects.ao.samples");
        if (a.contains("radius")) ao.radiusWorld = number(a["radius"], name, "effects.ao.radius");
        if (ao.samples < 1 || ao.samples > 16) fail(name, "'effects.ao.samples' must be in 1..16");
        if (!(ao.radiusWorld >= 0.0))
            fail(name, "'effects.ao.radius' must be >= 0 (0 = automatic)");
    }
    if (!a.is_boolean() || a.get<bool>()) s.settings.ao = ao;
}

/// `"effects.morph": {"t": 0.5, "fit": false, "frames": 0}`.
void readMorph(const json& m, const std::string& name, Scene& s) {
    onlyKeys(m, {"t", "fit", "frames"}, name, "effects.morph");
    double t = 0.5;
    if (m.contains("t")) t = number(m["t"], name, "effects.morph.t");
    if (!(t >= 0.0 && t <= 1.0))
        fail(name, "'effects.morph.t' is " + std::to_string(t) + "; expected [0, 1]");
    s.settings.morphT = t;
    if (m.contains("fit")) {
        if (!m["fit"].is_boolean()) fail(name, "'effects.morph.fit' must be true or false");
        s.fitMorph = m["fit"].get<bool>();
    }
    if (m.contains("frames")) {
        s.morphFrames = integer(m["frames"], name, "effects.morph.frames");
        if (s.morphFrames < 0) fail(name, "'effects.morph.frames' must be >= 0");
    }
}

/// `"effects"`: each effect the scene turns on. @return true if it holds a morph
bool readEffects(const json& fx, const std::string& name, Scene& s) {
    onlyKeys(fx, {"isovalue", "lod", "normals", "color", "morph", "shadows", "ao"}, name,
             "effects");
    if (fx.contains("isovalue"))
        s.settings.isovalue = number(fx["isovalue"], name, "effects.isovalue");
    if (fx.contains("lod")) {
        s.settings.maxLevel = integer(fx["lod"], name, "effects.lod");
        if (s.settings.maxLevel < 0) fail(name, "'effects.lod' must be >= 0");
    }
    try {
        if (fx.contains("normals"))
            s.settings.normals =
                parseNormalMode(text(fx["normals"], name, "effects.normals"), "'effects.normals'");
        if (fx.contains("color"))
            s.settings.color =
                parseColorMode(text(fx["color"], name, "effects.color"), "'effects.color'");
    } catch (const InputError& e) {
        fail(name, e.what());
    }
    if (fx.contains("shadows")) readShadows(fx["shadows"], name, s);
    if (fx.contains("ao")) readAmbientOcclusion(fx["ao"], name, s);
    if (fx.contains("morph")) readMorph(fx["morph"], name, s);
    return fx.contains("morph");
}

} // namespace

Scene parseScene(const std::string& source, const std::string& name, const std::string& baseDir) {
    json doc;
    try {
        doc = json::parse(source);
    } catch (const json::exception& e) {
        // parse_error, and out_of_range for a number beyond double's range (1e999)
        fail(name, std::string("is not valid JSON: ") + e.what());
    }
    Scene s;
    s.name = name;
    onlyKeys(doc, {"volumes", "image", "camera", "light", "effects", "max_iterations", "tolerance"},
             name, "");
    readVolumes(doc, name, baseDir, s);
    if (doc.contains("image")) readImage(doc["image"], name, s);
    if (doc.contains("camera")) readCamera(doc["camera"], name, s);
    if (doc.contains("light")) readLight(doc["light"], name, s);
    if (doc.contains("max_iterations"))
        s.settings.maxIterations = integer(doc["max_iterations"], name, "max_iterations");
    if (doc.contains("tolerance"))
        s.settings.toleranceWorld = number(doc["tolerance"], name, "tolerance");
    const bool morph = doc.contains("effects") && readEffects(doc["effects"], name, s);
    if (morph && !s.volumeB) fail(name, "'effects.morph' needs two 'volumes'");
    if (!morph && s.volumeB) fail(name, "two 'volumes' but no 'effects.morph'");
    return s;
}

Scene loadScene(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError("scene " + path + ": cannot be read");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string base = std::filesystem::path(path).parent_path().string();
    Scene s = parseScene(ss.str(), path, base);
    for (const std::string* v : {&s.volumeA, s.volumeB ? &*s.volumeB : nullptr})
        if (v && !std::filesystem::is_regular_file(*v))
            throw InputError("scene " + path + ": volume file " + *v + " does not exist");
    return s;
}

Scene sceneFromFlags(const SceneFlags& f) {
    if (f.volumes.empty() || f.volumes.size() > 2)
        throw InputError("give one .adf file, or two to morph");
    Scene s;
    s.name = "<command line>";
    s.volumeA = f.volumes[0];
    if (f.volumes.size() == 2) s.volumeB = f.volumes[1];
    if (f.width <= 0 || f.height <= 0 || f.width > 16384 || f.height > 16384)
        throw InputError("image width and height must be in 1..16384");
    s.width = f.width;
    s.height = f.height;
    if (!(f.fovYDegrees > 0.0 && f.fovYDegrees < 180.0))
        throw InputError("--fov must be in (0, 180) degrees");
    s.fovYDegrees = f.fovYDegrees;
    if (!f.camera.empty())
        s.camera = parseCamera(f.camera);
    else
        s.view = parseView(f.view);
    s.settings.isovalue = f.isovalue;
    s.settings.maxLevel = f.lod;
    s.settings.normals = parseNormalMode(f.normals, "--normals");
    s.settings.color = parseColorMode(f.color, "--color");
    s.settings.maxIterations = f.maxIterations;
    s.settings.toleranceWorld = f.toleranceWorld;
    s.settings.boundsCheck = f.boundsCheck;
    if (!(f.t >= 0.0 && f.t <= 1.0))
        throw InputError("--t " + std::to_string(f.t) + " is outside [0, 1]");
    if (s.volumeB) s.settings.morphT = f.t;
    s.fitMorph = f.fitMorph;
    if (f.morphFrames < 0 || (f.morphFrames > 0 && !s.volumeB))
        throw InputError("--frames needs two volumes (a morph) and N >= 1");
    s.morphFrames = f.morphFrames;
    return s;
}

Camera sceneCamera(const Scene& scene, const Box& surface) {
    if (scene.camera) return *scene.camera;
    return cameraFor(surface, scene.view, double(scene.width) / double(scene.height),
                     scene.fovYDegrees);
}

} // namespace adf::render
