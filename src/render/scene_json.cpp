// Reading a Scene from JSON (nlohmann-json). Every field is checked where it is read, and a problem is reported
// once, naming the field by its path ("shapes[2].radius"), so a scene author can fix it without a debugger.
#include "focus/scene.h"

#include <nlohmann/json.hpp>

#include <OpenImageIO/strutil.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>
#include <stdexcept>

#include "io/input_file.h"

namespace focus {

namespace {

using nlohmann::json;

/// A problem with one field; caught by loadScene, never thrown out of this file.
struct SceneError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& path, const std::string& problem) { throw SceneError(path + problem); }

std::string member(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

/// Rejects keys the object does not define, so a misspelt optional field is an error, not a silent default.
void checkKeys(const json& object, const std::string& path, std::initializer_list<const char*> known)
{
    if (!object.is_object())
        fail(path, " must be an object");
    for (const auto& item : object.items()) {
        bool found = false;
        for (const char* k : known)
            found = found || item.key() == k;
        if (!found) {
            std::vector<std::string> names(known.begin(), known.end());
            fail(member(path, item.key()), " is not a field here (known: " + OIIO::Strutil::join(names, ", ") + ")");
        }
    }
}

const json& required(const json& object, const std::string& path, const char* key)
{
    auto it = object.find(key);
    if (it == object.end())
        fail(member(path, key), " is missing");
    return *it;
}

double toNumber(const json& value, const std::string& path)
{
    if (!value.is_number())
        fail(path, " must be a number (got " + value.dump() + ")");
    return value.get<double>();
}

double number(const json& object, const std::string& path, const char* key)
{
    return toNumber(required(object, path, key), member(path, key));
}

double positive(const json& object, const std::string& path, const char* key)
{
    const double x = number(object, path, key);
    if (!(x > 0.0) || !std::isfinite(x))
        fail(member(path, key), " must be positive (got " + std::to_string(x) + ")");
    return x;
}

int positiveInt(const json& object, const std::string& path, const char* key)
{
    const double x = positive(object, path, key);
    if (x != std::floor(x) || x > 1e6)
        fail(member(path, key), " must be a whole number up to 1e6 (got " + std::to_string(x) + ")");
    return int(x);
}

Imath::V3d toVec3(const json& value, const std::string& path)
{
    if (!value.is_array() || value.size() != 3)
        fail(path, " must be an array of 3 numbers (got " + value.dump() + ")");
    return {toNumber(value[0], path + "[0]"), toNumber(value[1], path + "[1]"), toNumber(value[2], path + "[2]")};
}

Imath::V3d vec3(const json& object, const std::string& path, const char* key)
{
    return toVec3(required(object, path, key), member(path, key));
}

Imath::V3d direction(const json& object, const std::string& path, const char* key)
{
    const Imath::V3d v = vec3(object, path, key);
    if (!(v.length() > 0.0))
        fail(member(path, key), " must not be the zero vector");
    return v.normalized();
}

/// A colour is a number (grey) or [r, g, b].
Imath::C3f toColour(const json& value, const std::string& path)
{
    if (value.is_number())
        return Imath::C3f(float(value.get<double>()));
    const Imath::V3d c = toVec3(value, path);
    return Imath::C3f(float(c.x), float(c.y), float(c.z));
}

Imath::C3f colour(const json& object, const std::string& path, const char* key, Imath::C3f fallback)
{
    auto it = object.find(key);
    return it == object.end() ? fallback : toColour(*it, member(path, key));
}

SceneTexture readTexture(const json& value, const std::string& path)
{
    SceneTexture texture;
    if (!value.is_object()) {
        texture.colourA = texture.colourB = toColour(value, path);
        return texture;
    }
    const json& type = required(value, path, "type");
    if (type == "checker") {
        checkKeys(value, path, {"type", "scale", "colours"});
        texture.kind = SceneTexture::Kind::Checker;
    } else if (type == "noise") {
        checkKeys(value, path, {"type", "scale", "colours", "octaves"});
        texture.kind = SceneTexture::Kind::Noise;
        texture.octaves = value.contains("octaves") ? positiveInt(value, path, "octaves") : 4;
        if (texture.octaves > 16)
            fail(member(path, "octaves"), " must be at most 16");
    } else
        fail(member(path, "type"), ": " + type.dump() + " is not one of checker, noise");
    texture.scale = positive(value, path, "scale");
    const json& colours = required(value, path, "colours");
    const std::string coloursPath = member(path, "colours");
    if (!colours.is_array() || colours.size() != 2)
        fail(coloursPath, " must be an array of 2 colours");
    texture.colourA = toColour(colours[0], coloursPath + "[0]");
    texture.colourB = toColour(colours[1], coloursPath + "[1]");
    return texture;
}

SceneMaterial readMaterial(const std::string& name, const json& value, const std::string& path)
{
    checkKeys(value, path, {"albedo", "emission", "alpha"});
    SceneMaterial material;
    material.name = name;
    if (value.contains("albedo"))
        material.albedo = readTexture(value["albedo"], member(path, "albedo"));
    material.emission = colour(value, path, "emission", Imath::C3f(0.0f));
    if (value.contains("alpha")) {
        const double alpha = number(value, path, "alpha");
        if (!(alpha > 0.0 && alpha <= 1.0))
            fail(member(path, "alpha"), " must lie in (0, 1] (got " + std::to_string(alpha) + ")");
        material.alpha = float(alpha);
    }
    return material;
}

/// Row-vector rotation about one axis by `degrees` (x → y for the z axis, as Imath's matrices turn).
Imath::M33d rotationAbout(int axis, double degrees)
{
    const double r = degrees * M_PI / 180.0, c = std::cos(r), s = std::sin(r);
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    Imath::M33d m;
    m[a][a] = c;
    m[a][b] = s;
    m[b][a] = -s;
    m[b][b] = c;
    return m;
}

void readSphere(const json& value, const std::string& path, SceneShape& shape)
{
    checkKeys(value, path, {"type", "name", "material", "centre", "radius"});
    shape.kind = SceneShape::Kind::Sphere;
    shape.centre = vec3(value, path, "centre");
    shape.radius = positive(value, path, "radius");
}

void readBox(const json& value, const std::string& path, SceneShape& shape)
{
    checkKeys(value, path, {"type", "name", "material", "centre", "size", "rotate"});
    shape.kind = SceneShape::Kind::Box;
    shape.centre = vec3(value, path, "centre");
    const Imath::V3d size = vec3(value, path, "size");
    if (!(size.x > 0 && size.y > 0 && size.z > 0))
        fail(member(path, "size"), " must be positive along every axis");
    shape.halfSize = 0.5 * size;
    if (value.contains("rotate")) {
        const Imath::V3d degrees = vec3(value, path, "rotate");  // about x, then y, then z
        shape.toWorld = rotationAbout(0, degrees.x) * rotationAbout(1, degrees.y) * rotationAbout(2, degrees.z);
    }
}

void readPlane(const json& value, const std::string& path, SceneShape& shape)
{
    checkKeys(value, path, {"type", "name", "material", "point", "normal"});
    shape.kind = SceneShape::Kind::Plane;
    shape.centre = vec3(value, path, "point");
    shape.normal = direction(value, path, "normal");
}

SceneShape readShape(const json& value, const std::string& path, const std::map<std::string, int>& materials)
{
    if (!value.is_object())
        fail(path, " must be an object");
    const json& type = required(value, path, "type");
    SceneShape shape;
    if (type == "sphere")
        readSphere(value, path, shape);
    else if (type == "box")
        readBox(value, path, shape);
    else if (type == "plane")
        readPlane(value, path, shape);
    else
        fail(member(path, "type"), ": " + type.dump() + " is not one of sphere, box, plane");
    shape.name = value.contains("name") && value["name"].is_string() ? value["name"].get<std::string>() : path;
    const json& material = required(value, path, "material");
    auto it = material.is_string() ? materials.find(material.get<std::string>()) : materials.end();
    if (it == materials.end())
        fail(member(path, "material"), ": no material named " + material.dump());
    shape.material = it->second;
    return shape;
}

SceneLight readLight(const json& value, const std::string& path)
{
    if (!value.is_object())
        fail(path, " must be an object");
    SceneLight light;
    const json& type = required(value, path, "type");
    if (type == "point") {
        checkKeys(value, path, {"type", "position", "intensity"});
        light.position = vec3(value, path, "position");
    } else if (type == "directional") {
        checkKeys(value, path, {"type", "direction", "intensity"});
        light.kind = SceneLight::Kind::Directional;
        light.direction = direction(value, path, "direction");
    } else
        fail(member(path, "type"), ": " + type.dump() + " is not one of point, directional");
    light.intensity = toColour(required(value, path, "intensity"), member(path, "intensity"));
    return light;
}

SceneCamera readCamera(const json& value, const std::string& path)
{
    checkKeys(value, path, {"position", "lookAt", "up", "focalLength_mm", "sensorWidth_mm", "width", "height"});
    SceneCamera camera;
    camera.position = vec3(value, path, "position");
    camera.lookAt = vec3(value, path, "lookAt");
    if (value.contains("up"))
        camera.up = direction(value, path, "up");
    camera.focalLength_mm = positive(value, path, "focalLength_mm");
    camera.sensorWidth_mm = positive(value, path, "sensorWidth_mm");
    camera.width = positiveInt(value, path, "width");
    camera.height = positiveInt(value, path, "height");
    const Imath::V3d view = camera.lookAt - camera.position;
    if (!(view.length() > 0.0))
        fail(member(path, "lookAt"), " must differ from the position");
    if (!(view.normalized().cross(camera.up).length() > 1e-9))
        fail(member(path, "up"), " must not be parallel to the viewing direction");
    return camera;
}

const json& requiredArray(const json& root, const char* key)
{
    const json& value = required(root, "", key);
    if (!value.is_array())
        fail(key, " must be an array");
    return value;
}

void readScene(const json& root, Scene& scene)
{
    if (!root.is_object())
        fail("the scene", " must be a JSON object");
    checkKeys(root, "", {"units", "camera", "ambient", "materials", "lights", "shapes"});
    if (root.contains("units")) {
        const json& units = root["units"];
        auto unit = units.is_string() ? parseLengthUnit(units.get<std::string>()) : std::nullopt;
        if (!unit)
            fail("units", ": " + units.dump() + " is not one of m, cm, mm, in, ft");
        scene.units = *unit;
    }
    scene.camera = readCamera(required(root, "", "camera"), "camera");
    scene.ambient = colour(root, "", "ambient", Imath::C3f(0.0f));
    const json& materials = required(root, "", "materials");
    if (!materials.is_object())
        fail("materials", " must be an object of named materials");
    std::map<std::string, int> materialIndex;
    for (const auto& item : materials.items()) {
        materialIndex[item.key()] = int(scene.materials.size());
        scene.materials.push_back(readMaterial(item.key(), item.value(), "materials." + item.key()));
    }
    const json& shapes = requiredArray(root, "shapes");
    for (size_t i = 0; i < shapes.size(); ++i)
        scene.shapes.push_back(readShape(shapes[i], "shapes[" + std::to_string(i) + "]", materialIndex));
    if (root.contains("lights")) {
        const json& lights = requiredArray(root, "lights");
        for (size_t i = 0; i < lights.size(); ++i)
            scene.lights.push_back(readLight(lights[i], "lights[" + std::to_string(i) + "]"));
    }
}

/// nlohmann's what() without its "[json.exception.parse_error.101] " prefix.
std::string parseProblem(const json::exception& e)
{
    std::string what = e.what();
    if (size_t end = what.find("] "); what.rfind("[json.exception", 0) == 0 && end != std::string::npos)
        what = what.substr(end + 2);
    return what;
}

}  // namespace

bool loadScene(const std::string& path, Scene& scene, std::string* error)
{
    auto failWith = [&](const std::string& why) {
        if (error)
            *error = path + ": " + OIIO::Strutil::replace(why, "\n", " ", true);
        return false;
    };
    if (const std::string problem = detail::inputFileProblem(path, "a scene file"); !problem.empty())
        return failWith(problem);
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    if (!in)
        return failWith("cannot read the file");
    Scene loaded;
    loaded.source = path;
    try {
        readScene(json::parse(text.str()), loaded);
    } catch (const json::parse_error& e) {
        return failWith("bad JSON: " + parseProblem(e));
    } catch (const json::exception& e) {
        return failWith(parseProblem(e));
    } catch (const SceneError& e) {
        return failWith(e.what());
    }
    scene = std::move(loaded);
    return true;
}

}  // namespace focus
