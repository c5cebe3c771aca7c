// The ground truth of a refocus: distributed ray tracing through a thin lens (Cook et al. 1984), with the lens
// of Potmesil & Chakravarty §2 and the field of view of the pinhole render (CocModel::FixedFieldOfView).
#include "focus/render.h"

#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cmath>

#include "io/allocation.h"
#include "render/film.h"
#include "render/ray_trace.h"
#include "util/sampling.h"

namespace focus {

namespace {

bool differs(double a, double b) { return std::abs(a - b) > 1e-9 * std::max(std::abs(a), std::abs(b)); }

/// The lens in the scene's units: where the focus plane lies and how wide the aperture is.
struct SceneLens {
    double focusDepth;      ///< planar depth of the plane in focus
    double apertureRadius;  ///< (F/n) / 2
};

/// Point `s` of pixel (x, y)'s multi-jittered pattern on the lens, on the unit disc.
Imath::V2d lensSample(const ThinLensOptions& options, int x, int y, int s)
{
    return detail::concentricDisc(
        detail::correlatedMultiJitter(s, options.samplesPerPixel, detail::hashPixel(x, y, options.seed, 2)));
}

/// The ray from lens point `onLens` (unit disc) through the point of the focus plane that the pinhole ray of
/// film point `onFilm` (pixel units) meets.
detail::Ray thinLensRay(const detail::Film& film, const SceneLens& lens, const Imath::V2d& onFilm,
                        const Imath::V2d& onLens)
{
    const Imath::V3d focusPoint = film.pinholeDirection(onFilm.x, onFilm.y) * lens.focusDepth;
    const Imath::V3d lensPoint(lens.apertureRadius * onLens.x, lens.apertureRadius * onLens.y, 0.0);
    // Scaled to z = 1, so that t along it is planar depth as for the pinhole rays.
    return film.worldRay(lensPoint, (focusPoint - lensPoint) / lens.focusDepth);
}

/// Ray `s` of pixel (x, y): film and lens points come from two differently seeded multi-jittered patterns.
detail::Ray thinLensRay(const detail::Film& film, const SceneLens& lens, const ThinLensOptions& options, int x,
                        int y, int s)
{
    const Imath::V2d onFilm =
        detail::correlatedMultiJitter(s, options.samplesPerPixel, detail::hashPixel(x, y, options.seed, 1));
    return thinLensRay(film, lens, Imath::V2d(x + onFilm.x, y + onFilm.y), lensSample(options, x, y, s));
}

/// The variance, mean over R, G, B, of the radiance the rays from the pixel's centre through its lens points
/// bring: the integrand of the aperture integral alone, without the film's part (Soler et al. 2009 §4.1).
float lensVariance(const Scene& scene, const detail::Film& film, const SceneLens& lens,
                   const ThinLensOptions& options, int x, int y, detail::TraceContext& context)
{
    const int n = options.samplesPerPixel;
    const Imath::V2d centre(x + 0.5, y + 0.5);
    Imath::V3d sum(0.0), squares(0.0);
    for (int s = 0; s < n; ++s) {
        const detail::Ray ray = thinLensRay(film, lens, centre, lensSample(options, x, y, s));
        const Imath::C3f c = detail::traceCameraRay(scene, ray, context).colour;
        const Imath::V3d l(c.x, c.y, c.z);
        sum += l;
        squares += l * l;
    }
    const Imath::V3d spread = squares - sum * sum / double(n);  // Σ(L − L̄)² per channel
    return n > 1 ? float(std::max(0.0, (spread.x + spread.y + spread.z) / (3.0 * (n - 1)))) : 0.0f;
}

}  // namespace

std::string lensMismatch(const Lens& lens, const Scene& scene)
{
    const SceneCamera& camera = scene.camera;
    if (std::string why = validateLens(lens); !why.empty())
        return why;
    if (differs(lens.focalLength_mm, camera.focalLength_mm) || differs(lens.sensorWidth_mm, camera.sensorWidth_mm))
        return OIIO::Strutil::fmt::format(
            "the lens (focal length {} mm, film back {} mm) is not the scene camera ({} mm, {} mm)",
            lens.focalLength_mm, lens.sensorWidth_mm, camera.focalLength_mm, camera.sensorWidth_mm);
    if (lens.sceneUnits != scene.units)
        return OIIO::Strutil::fmt::format("the lens's scene units ({}) are not the scene's ({})",
                                          lengthUnitName(lens.sceneUnits), lengthUnitName(scene.units));
    if (lens.cocModel != CocModel::FixedFieldOfView)
        return "the thin-lens render keeps the pinhole field of view: it needs the lens model fov, not potmesil";
    return "";
}

bool renderThinLens(OIIO::ImageBuf& dst, const Scene& scene, const Lens& lens, const ThinLensOptions& options,
                    OIIO::ROI roi, int nthreads)
{
    detail::Film film;
    std::string why = lensMismatch(lens, scene);
    if (why.empty() && (options.samplesPerPixel < 1 || options.samplesPerPixel > (1 << 20)))
        why = "samplesPerPixel must lie in 1–1048576 (got " + std::to_string(options.samplesPerPixel) + ")";
    const double bytesPerPixel = (options.lensVariance ? 5 : 4) * sizeof(float);
    if (!why.empty()
        || !detail::setUpFilm(scene, options.width, options.height, roi, bytesPerPixel, options.maxMemory_bytes, film,
                              &why)) {
        dst.errorfmt("renderThinLens: {}", why);
        return false;
    }
    const double unit_mm = millimetresPer(scene.units);
    const SceneLens sceneLens{lens.focusDistance_mm / unit_mm, 0.5 * lens.apertureDiameter_mm() / unit_mm};
    std::vector<std::string> channels = {"R", "G", "B", "A"};
    if (options.lensVariance)
        channels.push_back("lensvariance");
    OIIO::ImageSpec spec = detail::filmSpec(scene, film, channels);
    // OpenEXR's standard "focus" (metres) and "aperture" (f-number), which OIIO calls "FNumber" as in Exif.
    spec.attribute("focus", float(lens.focusDistance_mm / 1000.0));
    spec.attribute("FNumber", float(lens.fNumber));
    OIIO::ImageBuf image(spec);
    if (const std::string problem = detail::allocationProblem(image); !problem.empty()) {
        dst.errorfmt("renderThinLens: {}", problem);
        return false;
    }
    detail::RayCounter counter;
    const int n = options.samplesPerPixel;
    detail::renderPixels(film.roi, nthreads, counter, options.progress, [&](int x, int y, detail::TraceContext& context) {
        Imath::C3f colour(0.0f);
        double alpha = 0.0;
        for (int s = 0; s < n; ++s) {
            const detail::RayRadiance r =
                detail::traceCameraRay(scene, thinLensRay(film, sceneLens, options, x, y, s), context);
            colour += r.colour;
            alpha += r.alpha;
        }
        colour /= float(n);
        const float variance = options.lensVariance ? lensVariance(scene, film, sceneLens, options, x, y, context) : 0;
        const float pixel[5] = {colour.x, colour.y, colour.z, float(alpha / n), variance};
        image.setpixel(x, y, pixel, int(channels.size()));
    });
    counter.report(options.stats);
    dst = std::move(image);
    return true;
}

}  // namespace focus
