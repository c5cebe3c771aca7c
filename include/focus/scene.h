// The scene the stage-one renderer draws (Potmesil & Chakravarty §3.1: the hidden-surface processor's input):
// a pinhole camera, shapes with Lambert / emissive materials and solid textures, point and directional lights.
// Scenes are JSON files; lengths are in the file's scene units (metres unless it says "units").
#pragma once
#include <string>
#include <vector>

#include <Imath/ImathColor.h>
#include <Imath/ImathMatrix.h>
#include <Imath/ImathVec.h>

#include "focus/units.h"

namespace focus {

/// A solid (3D) texture evaluated in the shape's own frame, so it needs no surface parametrisation.
struct SceneTexture {
    enum class Kind { Constant, Checker, Noise };
    Kind kind = Kind::Constant;
    Imath::C3f colourA{0.0f};  ///< the constant colour; checker's even cells; noise at 0
    Imath::C3f colourB{0.0f};  ///< checker's odd cells; noise at 1
    double scale = 1.0;        ///< checker cell / noise feature size, scene units
    int octaves = 1;           ///< noise: octaves of the fractal sum, each at half the size and half the weight
};

struct SceneMaterial {
    std::string name;
    SceneTexture albedo;            ///< Lambert reflectance; black (the default) for an emitter only
    Imath::C3f emission{0.0f};      ///< emitted radiance, added to the reflected light (may be ≫ 1)
    float alpha = 1.0f;             ///< coverage: 1 − alpha of the light from behind passes, unrefracted
};

struct SceneShape {
    enum class Kind { Sphere, Box, Plane };
    Kind kind = Kind::Sphere;
    std::string name;            ///< for messages; "shapes[i]" when the file gives none
    Imath::V3d centre{0.0};      ///< sphere and box centre; the plane's point and its texture origin
    double radius = 0.0;         ///< sphere
    Imath::V3d halfSize{0.0};    ///< box: half its edge lengths, in its own frame
    Imath::M33d toWorld;         ///< box: rotation of its own frame into the world (row vectors, Imath style)
    Imath::V3d normal{0, 0, 1};  ///< plane, unit length
    int material = 0;            ///< index into Scene::materials
};

struct SceneLight {
    enum class Kind { Point, Directional };
    Kind kind = Kind::Point;
    Imath::V3d position{0.0};     ///< point
    Imath::V3d direction{0, 1, 0};  ///< directional: unit vector towards the light
    /// Radiance of a white surface facing the light: at one scene unit from a point light (it falls as 1/d²),
    /// anywhere for a directional one. Lambert's 1/π is folded in, so 1 lights white to 1.
    Imath::C3f intensity{1.0f};
};

/// A pinhole camera (the paper's "pinhole camera model"); the film back and focal length fix the field of view.
struct SceneCamera {
    Imath::V3d position{0.0};
    Imath::V3d lookAt{0, 0, 1};
    Imath::V3d up{0, 1, 0};
    double focalLength_mm = 50.0;
    double sensorWidth_mm = 36.0;  ///< film-back width; the height follows the image's aspect (square pixels)
    int width = 512;
    int height = 512;
};

struct Scene {
    std::string source;  ///< the file it was read from
    LengthUnit units = LengthUnit::Metre;
    SceneCamera camera;
    Imath::C3f ambient{0.0f};  ///< light reaching every surface unshadowed (radiance of a white surface)
    std::vector<SceneMaterial> materials;
    std::vector<SceneShape> shapes;
    std::vector<SceneLight> lights;
};

/// Reads a scene from a JSON file. False with a one-line *error "PATH: what is wrong" (a missing file, bad
/// JSON with its line and column, an unknown shape type, a missing, mistyped or unknown field named by its
/// path, e.g. "shapes[2].radius"). The file holds one object; [x, y, z] are arrays of numbers, a colour is
/// a number (grey) or [r, g, b]; fields in brackets are optional:
///   [units]      "m" (default), "cm", "mm", "in" or "ft": the unit of every length below and of Z
///   camera       {position, lookAt, [up: [0, 1, 0]], focalLength_mm, sensorWidth_mm, width, height}
///   [ambient]    colour (default 0)
///   materials    {NAME: {[albedo], [emission], [alpha: 1]}}: albedo is a colour or a texture
///                {type: "checker", scale, colours: [a, b]} or {type: "noise", scale, [octaves: 4], colours}
///   shapes       [{type: "sphere", centre, radius, material, [name]},
///                 {type: "box", centre, size: [x, y, z], [rotate: degrees about x, then y, then z], material},
///                 {type: "plane", point, normal, material}]
///   [lights]     [{type: "point", position, intensity}, {type: "directional", direction, intensity}]
/// The world is left-handed as camera space is (pbrt's convention): looking along +z with y up, +x is right.
bool loadScene(const std::string& path, Scene& scene, std::string* error);

/// The OpenEXR worldToCamera matrix (row vectors, as Imath multiplies): camera space is left-handed with x
/// right, y up and +z the viewing direction, so a point's camera-space z is its planar depth.
Imath::M44d worldToCamera(const SceneCamera& camera);

/// Focal length in pixels of an image `imageWidth_px` wide: f_px = F · width / film-back width.
double focalLength_px(const SceneCamera& camera, int imageWidth_px);

/// The OpenEXR worldToNDC matrix of a `width`×`height` image: after the homogeneous divide, x and y run 0–1
/// from the display window's upper-left to its lower-right corner.
Imath::M44d worldToNDC(const SceneCamera& camera, int width, int height);

}  // namespace focus
