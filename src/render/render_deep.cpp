// The hidden-surface processor's deep output: every surface a pixel's rays meet, with colour, alpha and depth,
// so that a deep refocus can uncover what the pinhole render hides (Potmesil & Chakravarty §3.1 keep one
// surface per sample; deep images keep them all).
#include "focus/render.h"

#include <OpenImageIO/deepdata.h>

#include "render/deep_pixel.h"
#include "render/film.h"
#include "render/pinhole_rays.h"
#include "render/ray_trace.h"
#include "util/roi_index.h"

namespace focus {

namespace {

/// The surfaces pixel (x, y)'s rays meet, as tidy over-composited samples.
void deepPixel(const Scene& scene, const detail::Film& film, const DeepOptions& options, int x, int y,
               detail::TraceContext& context, std::vector<detail::DeepSample>& samples)
{
    // DeepHits::All renders every shape as its own pass: only the shape itself hides its far side.
    const bool allHits = options.hits == DeepHits::All;
    const auto occlusion = allHits ? detail::Occlusion::ByOwnShapeOnly : detail::Occlusion::ByEverything;
    const int rays = options.supersample * options.supersample;
    const double weight = 1.0 / rays;
    detail::DeepPixelBuilder builder;
    for (int i = 0; i < rays; ++i) {
        const detail::Ray ray = detail::pinholeRay(film, options, x, y, i);
        ++context.cameraRays;
        detail::intersectScene(scene, ray, 0.0, INFINITY, context.hits);
        detail::forEachVisibleHit(scene, context.hits, occlusion,
                                  [&](const detail::SurfaceHit& hit, int ordinal, double coverage) {
                                      const double share = weight * coverage;
                                      const Imath::C3f radiance =
                                          detail::surfaceRadiance(scene, ray, hit, context.shading);
                                      builder.add(allHits ? hit.shape : 0, hit.shape, ordinal, hit.t, share,
                                                  radiance * float(share));
                                  });
    }
    builder.finish(samples);
}

/// Copies the samples into the deep image; samples of different passes at one depth are merged as OpenEXR
/// merges coincident samples, which leaves the image tidy.
void storeSamples(OIIO::ImageBuf& image, const std::vector<std::vector<detail::DeepSample>>& pixels)
{
    OIIO::DeepData& deep = *image.deepdata();
    std::vector<unsigned int> counts(pixels.size());
    for (size_t p = 0; p < pixels.size(); ++p)
        counts[p] = unsigned(pixels[p].size());
    deep.set_all_samples(counts);
    for (size_t p = 0; p < pixels.size(); ++p) {
        const int64_t pixel = int64_t(p);
        for (size_t s = 0; s < pixels[p].size(); ++s) {
            const detail::DeepSample& d = pixels[p][s];
            const float values[6] = {d.colour.x, d.colour.y, d.colour.z, d.alpha, d.depth, d.depth};
            for (int c = 0; c < 6; ++c)
                deep.set_deep_value(pixel, c, int(s), values[c]);
        }
        deep.merge_overlaps(pixel);
    }
}

}  // namespace

bool renderDeep(OIIO::ImageBuf& dst, const Scene& scene, const DeepOptions& options, OIIO::ROI roi, int nthreads)
{
    detail::Film film;
    std::string why;
    // Per pixel: its list of samples, then the deep image's sample count, capacity and offset.
    const double bytesPerPixel = sizeof(std::vector<detail::DeepSample>) + 3 * sizeof(unsigned int);
    if (!detail::setUpPinholeFilm(scene, options, roi, bytesPerPixel, film, &why)) {
        dst.errorfmt("renderDeep: {}", why);
        return false;
    }
    std::vector<std::vector<detail::DeepSample>> pixels(film.roi.npixels());
    detail::RayCounter counter;
    detail::renderPixels(film.roi, nthreads, counter, options.progress, [&](int x, int y, detail::TraceContext& context) {
        const size_t index = detail::pixelIndex(film.roi, x, y);
        deepPixel(scene, film, options, x, y, context, pixels[index]);
    });
    OIIO::ImageBuf image(detail::filmSpec(scene, film, {"R", "G", "B", "A", "Z", "ZBack"}, true));
    storeSamples(image, pixels);
    counter.report(options.stats);
    dst = std::move(image);
    return true;
}

}  // namespace focus
