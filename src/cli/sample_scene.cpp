#include "focus/cli/sample_scene.h"

#include <OpenImageIO/imagebufalgo_util.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "focus/image_io.h"
#include "io/allocation.h"

namespace focus {

namespace {

struct Vec3 {
    double x, y, z;
};
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 normalize(Vec3 a) { return a * (1.0 / std::sqrt(dot(a, a))); }

struct Hit {
    double t = std::numeric_limits<double>::infinity();
    Vec3 point{}, normal{};
    int id = 0;
};

struct Sphere {
    Vec3 centre;
    double radius;
    Vec3 colourA, colourB;
};

// Camera at the origin looking down +z, y up; depth is the planar z of the hit.
const std::array<Sphere, 3> kSpheres = {{
    {{-0.36, -0.23, 1.2}, 0.12, {0.80, 0.18, 0.10}, {0.95, 0.80, 0.30}},
    {{0.12, -0.05, 2.6}, 0.30, {0.10, 0.55, 0.20}, {0.85, 0.90, 0.80}},
    {{0.95, 0.10, 4.2}, 0.45, {0.15, 0.25, 0.75}, {0.70, 0.80, 0.95}},
}};
constexpr double kFloorY = -0.35;
/// The most colour samples per pixel along each axis, and in a frame: bounds on the time a scene takes.
constexpr int kMostSupersample = 16;
constexpr double kMostColourSamples = double(1 << 30);
constexpr double kWallZ = 6.0;
const Vec3 kLightDir = normalize({-0.4, 0.8, -0.45});  // towards the light

double checker(double a, double b, double size)
{
    return (int(std::floor(a / size)) + int(std::floor(b / size))) & 1 ? 1.0 : 0.0;
}

void intersectSpheres(Vec3 dir, Hit& hit)
{
    for (size_t i = 0; i < kSpheres.size(); ++i) {
        const Sphere& s = kSpheres[i];
        const double b = dot(dir, s.centre);
        const double c = dot(s.centre, s.centre) - s.radius * s.radius;
        const double disc = b * b - dot(dir, dir) * c;
        if (disc < 0)
            continue;
        const double t = (b - std::sqrt(disc)) / dot(dir, dir);
        if (t > 0 && t < hit.t) {
            hit.t = t;
            hit.point = dir * t;
            hit.normal = normalize(hit.point - s.centre);
            hit.id = int(i) + 3;
        }
    }
}

Hit intersect(Vec3 dir)
{
    Hit hit;
    if (dir.y < 0) {  // floor
        const double t = kFloorY / dir.y;
        if (t * dir.z < kWallZ) {
            hit = {t, dir * t, {0, 1, 0}, 1};
        }
    }
    if (const double t = kWallZ / dir.z; t < hit.t)  // wall
        hit = {t, dir * t, {0, 0, -1}, 2};
    intersectSpheres(dir, hit);
    return hit;
}

bool inShadow(Vec3 point)
{
    for (const Sphere& s : kSpheres) {
        const Vec3 oc = point - s.centre;
        const double b = dot(oc, kLightDir);
        const double c = dot(oc, oc) - s.radius * s.radius;
        if (b * b - c > 0 && -b - std::sqrt(b * b - c) > 1e-6)
            return true;
    }
    return false;
}

/// Albedo of the surface at a hit, plus emission for the small lights on the wall.
std::array<double, 3> shade(const Hit& hit)
{
    std::array<double, 3> albedo{0.5, 0.5, 0.5};
    std::array<double, 3> emission{0, 0, 0};
    const Vec3& p = hit.point;
    if (hit.id == 1) {
        const double c = checker(p.x, p.z, 0.35);
        albedo = {0.25 + 0.5 * c, 0.22 + 0.45 * c, 0.2 + 0.4 * c};
    } else if (hit.id == 2) {
        const double c = checker(p.x, p.y, 0.5);
        albedo = {0.35 + 0.3 * c, 0.3 + 0.3 * c, 0.4 + 0.25 * c};
        // A grid of small bright lights: bokeh balls once defocused.
        const double gx = p.x / 0.6 - std::floor(p.x / 0.6) - 0.5, gy = p.y / 0.6 - std::floor(p.y / 0.6) - 0.5;
        if (p.y > 0.2 && gx * gx + gy * gy < 0.0009)
            emission = {30.0, 22.0, 10.0};
    } else if (hit.id >= 3) {
        const Sphere& s = kSpheres[size_t(hit.id - 3)];
        const Vec3 n = hit.normal;
        const double c = checker(std::atan2(n.z, n.x) * 4.0, std::acos(std::clamp(n.y, -1.0, 1.0)) * 4.0, 1.0);
        albedo = {s.colourA.x + (s.colourB.x - s.colourA.x) * c, s.colourA.y + (s.colourB.y - s.colourA.y) * c,
                  s.colourA.z + (s.colourB.z - s.colourA.z) * c};
    }
    const double lambert = std::max(0.0, dot(hit.normal, kLightDir)) * (inShadow(hit.point) ? 0.0 : 1.0);
    const double light = 0.15 + 0.85 * lambert;
    return {albedo[0] * light + emission[0], albedo[1] * light + emission[1], albedo[2] * light + emission[2]};
}

/// Why `opt` makes no image in bounded time and memory; "" when it does.
std::string sceneProblem(const SampleSceneOptions& opt)
{
    if (opt.width < 1 || opt.height < 1 || !(opt.focalLength_mm > 0) || !(opt.sensorWidth_mm > 0))
        return "size, focal length and film back must be positive";
    if (opt.supersample < 1 || opt.supersample > kMostSupersample)
        return OIIO::Strutil::fmt::format("supersample={} must lie in 1–{}", opt.supersample, kMostSupersample);
    const double pixels = double(opt.width) * opt.height;
    if (const double samples = pixels * opt.supersample * opt.supersample; samples > kMostColourSamples)
        return OIIO::Strutil::fmt::format("{}x{} pixels at supersample={} are {:.3g} colour samples, more than {:.3g}",
                                          opt.width, opt.height, opt.supersample, samples, kMostColourSamples);
    return memoryLimitProblem(OIIO::Strutil::fmt::format("a {}x{} image", opt.width, opt.height),
                              pixels * 6 * sizeof(float), opt.maxMemory_bytes);
}

}  // namespace

bool renderSampleScene(OIIO::ImageBuf& dst, const SampleSceneOptions& opt, int nthreads)
{
    if (const std::string problem = sceneProblem(opt); !problem.empty()) {
        dst.errorfmt("renderSampleScene: {}", problem);
        return false;
    }
    OIIO::ImageSpec spec(opt.width, opt.height, 6, OIIO::TypeFloat);
    spec.channelnames = {"R", "G", "B", "A", "Z", "id"};
    spec.alpha_channel = 3;
    spec.z_channel = 4;
    spec.attribute("focalLength", float(opt.focalLength_mm));
    spec.attribute("focus:sensorWidth", float(opt.sensorWidth_mm));
    OIIO::ImageBuf image(spec);
    if (const std::string problem = detail::allocationProblem(image); !problem.empty()) {
        dst.errorfmt("renderSampleScene: {}", problem);
        return false;
    }
    const double f_px = opt.focalLength_mm * opt.width / opt.sensorWidth_mm;
    const int n = opt.supersample;
    OIIO::ImageBufAlgo::parallel_image(image.roi(), nthreads, [&](OIIO::ROI roi) {
        for (int y = roi.ybegin; y < roi.yend; ++y)
            for (int x = roi.xbegin; x < roi.xend; ++x) {
                std::array<double, 3> rgb{0, 0, 0};
                for (int sy = 0; sy < n; ++sy)
                    for (int sx = 0; sx < n; ++sx) {
                        const double px = x + (sx + 0.5) / n, py = y + (sy + 0.5) / n;
                        const Vec3 dir{(px - 0.5 * opt.width) / f_px, -(py - 0.5 * opt.height) / f_px, 1.0};
                        const auto c = shade(intersect(dir));
                        for (int k = 0; k < 3; ++k)
                            rgb[size_t(k)] += c[size_t(k)] / (n * n);
                    }
                const Vec3 centre{(x + 0.5 - 0.5 * opt.width) / f_px, -(y + 0.5 - 0.5 * opt.height) / f_px, 1.0};
                const Hit hit = intersect(centre);
                const float pixel[6] = {float(rgb[0]), float(rgb[1]), float(rgb[2]), 1.0f,
                                        float(hit.point.z), float(hit.id)};
                image.setpixel(x, y, pixel, 6);
            }
    });
    dst = std::move(image);
    return true;
}

}  // namespace focus
