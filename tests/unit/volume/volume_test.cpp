// Fog volumes on real VDB files written by writeFogShape: Beer–Lambert through a slab, the deep samples' bounds,
// flattening against the direct render, the camera from a render's header, and fog refocused with surfaces.
#include "focus/volume.h"

#include <gtest/gtest.h>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <cstdio>

#include "focus/defocus.h"
#include "focus/fog_shape.h"
#include "focus/render.h"
#include "focus/scene.h"
#include "test_support.h"

namespace {

using focus::test::scratchDir;
using focus::test::potmesilLens;

/// The paper's camera: 55 mm on 30 mm film at the origin looking along +z, scene units mm.
focus::VolumeCamera potmesilCamera(int size)
{
    focus::VolumeCamera camera;
    camera.camera.focalLength_mm = 55.0;
    camera.camera.sensorWidth_mm = 30.0;
    camera.camera.width = camera.camera.height = size;
    camera.units = focus::LengthUnit::Millimetre;
    return camera;
}

focus::FogVolume writeAndRead(const focus::FogShape& shape, const focus::FogGridNames& names = {})
{
    const std::string path = scratchDir() + "/fog.vdb";
    std::string error;
    EXPECT_TRUE(focus::writeFogShape(path, shape, &error)) << error;
    focus::FogVolume volume;
    EXPECT_TRUE(focus::readFogVolume(path, names, volume, &error)) << error;
    return volume;
}

/// A slab `thickness` mm thick from z = 100 mm on, wider than the view, of extinction `density` per mm.
focus::FogShape slab(double thickness, double voxelSize, double density)
{
    focus::FogShape shape;
    shape.kind = focus::FogShape::Kind::Box;
    shape.centre = Imath::V3d(0.0, 0.0, 100.0 + 0.5 * thickness);
    shape.halfSize = Imath::V3d(40.0, 40.0, 0.5 * thickness);
    shape.voxelSize = voxelSize;
    shape.density = density;
    return shape;
}

/// A lit puff of smoke 100 mm in front of the camera.
focus::FogShape puff()
{
    focus::FogShape shape;
    shape.centre = Imath::V3d(3.0, -2.0, 100.0);
    shape.radius = 20.0;
    shape.voxelSize = 1.0;
    shape.density = 0.15;
    shape.seed = 7;
    return shape;
}

/// World length of the ray through pixel (x, y)'s centre per unit of planar depth (1 on the optical axis).
double raySlant(const focus::VolumeCamera& c, int x, int y)
{
    const double f = focus::focalLength_px(c.camera, c.camera.width);
    const double dx = (x + 0.5 - 0.5 * c.camera.width) / f, dy = (y + 0.5 - 0.5 * c.camera.height) / f;
    return std::sqrt(1.0 + dx * dx + dy * dy);
}

OIIO::ImageBuf flattened(const OIIO::ImageBuf& deep)
{
    OIIO::ImageBuf flat = OIIO::ImageBufAlgo::flatten(deep);
    EXPECT_FALSE(flat.has_error()) << flat.geterror();
    return flat;
}

/// The largest relative error of the flattened transmittance against exp(−σ·d·slant), over every pixel.
double worstTransmittanceError(const OIIO::ImageBuf& flat, const focus::VolumeCamera& camera, double opticalDepth)
{
    const int alpha = flat.spec().channelindex("A");
    double worst = 0.0;
    for (OIIO::ImageBuf::ConstIterator<float> p(flat); !p.done(); ++p) {
        const double expected = std::exp(-opticalDepth * raySlant(camera, p.x(), p.y()));
        worst = std::max(worst, std::abs((1.0 - p[alpha]) - expected) / expected);
    }
    return worst;
}

TEST(VolumeDeep, UniformSlabTransmittanceIsBeerLambert)
{
    // σ·d = 0.2/mm · 10 mm on the axis; three voxel sizes (and so three grid transforms) that tile the slab.
    const focus::VolumeCamera camera = potmesilCamera(48);
    for (double voxelSize : {1.0, 0.625, 2.5}) {
        const focus::FogVolume volume = writeAndRead(slab(10.0, voxelSize, 0.2));
        OIIO::ImageBuf deep;
        ASSERT_TRUE(focus::volumeToDeep(deep, volume, camera)) << deep.geterror();
        const double worst = worstTransmittanceError(flattened(deep), camera, 2.0);
        std::printf("slab, voxel %.3f mm: largest relative transmittance error %.3g%%\n", voxelSize, 100.0 * worst);
        EXPECT_LT(worst, 0.01) << "voxel " << voxelSize;
    }
}

TEST(VolumeDeep, DenseFogIsSplitIntoBoundedTidySamples)
{
    // σ = 0.6/mm over 5 mm: each half-voxel step has alpha 0.26, above the 0.25 bound, so steps are split.
    const focus::VolumeCamera camera = potmesilCamera(24);
    const focus::FogVolume volume = writeAndRead(slab(5.0, 1.0, 0.6));
    focus::VolumeOptions options;
    OIIO::ImageBuf deep;
    ASSERT_TRUE(focus::volumeToDeep(deep, volume, camera, options)) << deep.geterror();
    ASSERT_TRUE(deep.deep());
    EXPECT_EQ(deep.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "Z", "ZBack"}));
    const OIIO::DeepData& d = *deep.deepdata();
    const double maxThickness = 8.0 * 0.5 * volume.voxelSize;
    for (int64_t p = 0; p < d.pixels(); ++p) {
        ASSERT_GT(d.samples(p), 0);
        for (int s = 0; s < d.samples(p); ++s) {
            const float z = d.deep_value(p, 4, s), zBack = d.deep_value(p, 5, s);
            EXPECT_LE(d.deep_value(p, 3, s), options.maxSampleAlpha + 1e-6f);
            EXPECT_LT(z, zBack);  // a volume sample
            EXPECT_LE(zBack - z, maxThickness + 1e-4);
            if (s > 0) {
                EXPECT_GE(z, d.deep_value(p, 5, s - 1));  // sorted, not overlapping
            }
        }
    }
    // Transmittance e^−3 in pieces of alpha ≤ 0.25 takes at least ⌈3 / −ln 0.75⌉ = 11 samples.
    EXPECT_GE(d.samples(12 * 24 + 12), 11);
    const double worst = worstTransmittanceError(flattened(deep), camera, 3.0);
    std::printf("dense slab (T = %.4f on the axis): largest relative transmittance error %.3g%%\n", std::exp(-3.0),
                100.0 * worst);
    EXPECT_LT(worst, 0.01);
}

TEST(VolumeDeep, FlattenedSamplesEqualTheDirectRender)
{
    // Emission read from the density grid exercises the emission path; light, shadowing and ambient all on.
    const focus::FogVolume volume = writeAndRead(puff(), {"density", "density", ""});
    const focus::VolumeCamera camera = potmesilCamera(48);
    focus::VolumeOptions options;
    options.lightDirection = Imath::V3d(-1.0, 1.0, -1.0);
    options.lightIntensity = Imath::C3f(0.9f, 0.8f, 0.7f);
    options.ambient = Imath::C3f(0.1f);
    options.albedo = Imath::C3f(0.9f, 0.9f, 1.0f);
    options.emissionScale = 0.5;
    OIIO::ImageBuf deep, direct;
    ASSERT_TRUE(focus::volumeToDeep(deep, volume, camera, options)) << deep.geterror();
    ASSERT_TRUE(focus::renderVolume(direct, volume, camera, options)) << direct.geterror();
    const OIIO::ImageBuf flat = flattened(deep);
    float largest = 0.0f, worst = 0.0f;
    for (OIIO::ImageBuf::ConstIterator<float> p(direct); !p.done(); ++p)
        for (int c = 0; c < 4; ++c) {
            largest = std::max(largest, p[c]);
            worst = std::max(worst, std::abs(flat.getchannel(p.x(), p.y(), 0, c) - p[c]));
        }
    std::printf("puff: flattened deep vs direct render, largest difference %.3g (largest value %.3g)\n", worst,
                largest);
    EXPECT_GT(largest, 0.3f);  // the puff is there and lit
    EXPECT_LT(worst, 1e-4f);
}

TEST(VolumeDeep, SamplesDoNotDependOnThreads)
{
    const focus::FogVolume volume = writeAndRead(puff());
    const focus::VolumeCamera camera = potmesilCamera(32);
    OIIO::ImageBuf one, many;
    ASSERT_TRUE(focus::volumeToDeep(one, volume, camera, {}, {}, 1));
    ASSERT_TRUE(focus::volumeToDeep(many, volume, camera, {}, {}, 4));
    const OIIO::DeepData &a = *one.deepdata(), &b = *many.deepdata();
    ASSERT_EQ(a.pixels(), b.pixels());
    for (int64_t p = 0; p < a.pixels(); ++p) {
        ASSERT_EQ(a.samples(p), b.samples(p));
        for (int s = 0; s < a.samples(p); ++s)
            for (int c = 0; c < 6; ++c)
                ASSERT_EQ(a.deep_value(p, c, s), b.deep_value(p, c, s));
    }
}

TEST(VolumeDeep, RegionOfInterestRendersThosePixelsOfTheFrame)
{
    const focus::FogVolume volume = writeAndRead(puff());
    const focus::VolumeCamera camera = potmesilCamera(32);
    OIIO::ImageBuf whole, part;
    ASSERT_TRUE(focus::renderVolume(whole, volume, camera));
    const OIIO::ROI roi(8, 20, 10, 24);
    ASSERT_TRUE(focus::renderVolume(part, volume, camera, {}, roi));
    EXPECT_EQ(OIIO::roi_intersection(part.roi(), roi), part.roi());
    EXPECT_EQ(part.roi().npixels(), roi.npixels());
    EXPECT_EQ(part.roi_full(), whole.roi());
    for (OIIO::ImageBuf::ConstIterator<float> p(part); !p.done(); ++p)
        EXPECT_EQ(p[3], whole.getchannel(p.x(), p.y(), 0, 3));
}

TEST(VolumeGrids, MissingAndMistypedGridsAreOneLineErrors)
{
    const std::string path = scratchDir() + "/fog.vdb";
    std::string error;
    ASSERT_TRUE(focus::writeFogShape(path, puff(), &error)) << error;
    focus::FogVolume volume;
    EXPECT_FALSE(focus::readFogVolume(path, {"smoke", "", ""}, volume, &error));
    EXPECT_EQ(error, path + ": no grid 'smoke' (it has: density)");
    EXPECT_FALSE(focus::readFogVolume(path, {"density", "", "density"}, volume, &error));
    EXPECT_EQ(error, path + ": grid 'density' holds float values, not vec3s");
    EXPECT_FALSE(focus::readFogVolume(scratchDir() + "/none.vdb", {}, volume, &error));
    EXPECT_NE(error.find("none.vdb"), std::string::npos) << error;
    std::vector<std::string> names;
    ASSERT_TRUE(focus::listFogGrids(path, names, &error)) << error;
    EXPECT_EQ(names, std::vector<std::string>{"density"});
}

/// A render's header through an EXR file, as --camera:from= reads it.
OIIO::ImageSpec renderedHeader(const focus::Scene& scene)
{
    OIIO::ImageBuf image;
    focus::PinholeOptions options;
    EXPECT_TRUE(focus::renderPinhole(image, scene, options)) << image.geterror();
    const std::string path = scratchDir() + "/render.exr";
    EXPECT_TRUE(image.write(path)) << image.geterror();
    return OIIO::ImageBuf(path).spec();
}

void expectMatrixNear(const Imath::M44d& a, const Imath::M44d& b)
{
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            EXPECT_NEAR(a[i][j], b[i][j], 1e-5 * std::max(1.0, std::abs(b[i][j]))) << i << "," << j;
}

TEST(VolumeCamera, FromARendersHeaderIsTheRendersCamera)
{
    focus::Scene scene;  // no shapes: only the camera matters
    scene.units = focus::LengthUnit::Centimetre;
    scene.camera.position = Imath::V3d(120.0, -40.0, -300.0);
    scene.camera.lookAt = Imath::V3d(10.0, 20.0, 500.0);
    scene.camera.up = Imath::V3d(0.2, 1.0, 0.0);
    scene.camera.focalLength_mm = 35.0;
    scene.camera.sensorWidth_mm = 24.0;
    scene.camera.width = 40;
    scene.camera.height = 30;
    focus::VolumeCamera camera;
    std::string error;
    ASSERT_TRUE(focus::cameraFromSpec(renderedHeader(scene), camera, &error)) << error;
    expectMatrixNear(focus::worldToCamera(camera.camera), focus::worldToCamera(scene.camera));
    expectMatrixNear(focus::worldToNDC(camera.camera, 40, 30), focus::worldToNDC(scene.camera, 40, 30));
    EXPECT_NEAR(camera.camera.focalLength_mm, 35.0, 1e-5);
    EXPECT_NEAR(camera.camera.sensorWidth_mm, 24.0, 1e-4);
    EXPECT_EQ(camera.camera.width, 40);
    EXPECT_EQ(camera.camera.height, 30);
    EXPECT_EQ(camera.units, focus::LengthUnit::Centimetre);
}

TEST(VolumeCamera, HeadersItCannotHoldAreOneLineErrors)
{
    focus::Scene scene;
    scene.camera.width = scene.camera.height = 8;
    OIIO::ImageSpec spec = renderedHeader(scene);
    focus::VolumeCamera camera;
    std::string error;
    Imath::M44f scaled = *static_cast<const Imath::M44f*>(spec.find_attribute("worldToCamera")->data());
    scaled.scale(Imath::V3f(2.0f));
    OIIO::ImageSpec scaledSpec = spec;
    scaledSpec.attribute("worldToCamera", OIIO::TypeMatrix44, &scaled);
    EXPECT_FALSE(focus::cameraFromSpec(scaledSpec, camera, &error));
    EXPECT_NE(error.find("scales"), std::string::npos) << error;
    spec.erase_attribute("worldToCamera");
    EXPECT_FALSE(focus::cameraFromSpec(spec, camera, &error));
    EXPECT_NE(error.find("worldToCamera"), std::string::npos) << error;
}

// ---- Fog and surfaces refocused together (needs the deep defocus) ----

focus::Scene potmesilScene(int size)
{
    focus::Scene scene;
    std::string error;
    EXPECT_TRUE(focus::loadScene(std::string(FOCUS_SOURCE_DIR) + "/samples/potmesil.json", scene, &error)) << error;
    scene.camera.width = scene.camera.height = size;
    return scene;
}

/// The shipped puff (samples/puff.vdb) and the potmesil surfaces as one deep image, and its flattened composite.
struct FogAndSurfaces {
    OIIO::ImageBuf merged, composite, fogAlpha;
};

FogAndSurfaces renderFogAndSurfaces(int size)
{
    FogAndSurfaces out;
    const focus::Scene scene = potmesilScene(size);
    focus::DeepOptions surfaceOptions;
    surfaceOptions.hits = focus::DeepHits::All;  // what the fog and the foreground hide, for the deep refocus
    OIIO::ImageBuf surfaces, fog;
    EXPECT_TRUE(focus::renderDeep(surfaces, scene, surfaceOptions)) << surfaces.geterror();
    focus::VolumeCamera camera;
    std::string error;
    EXPECT_TRUE(focus::cameraFromSpec(surfaces.spec(), camera, &error)) << error;
    focus::FogVolume volume;
    EXPECT_TRUE(focus::readFogVolume(std::string(FOCUS_SOURCE_DIR) + "/samples/puff.vdb", {}, volume, &error))
        << error;
    EXPECT_TRUE(focus::volumeToDeep(fog, volume, camera)) << fog.geterror();
    out.fogAlpha = OIIO::ImageBufAlgo::channels(flattened(fog), 1, {3});
    out.merged = OIIO::ImageBufAlgo::deep_merge(surfaces, fog);
    EXPECT_FALSE(out.merged.has_error()) << out.merged.geterror();
    out.composite = flattened(out.merged);
    return out;
}

OIIO::ImageBuf refocus(const OIIO::ImageBuf& src, const focus::Lens& lens, std::string* error)
{
    OIIO::ImageBuf dst;
    if (!focus::defocus(dst, src, lens, focus::DefocusOptions{}))
        *error = dst.geterror();
    return dst;
}

struct Difference {
    double mean = 0.0;
    double largest = 0.0;
    int pixels = 0;
};

/// |a − b| over R, G, B of the pixels whose fog alpha `select` picks.
template <class Select>
Difference difference(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, const OIIO::ImageBuf& fogAlpha,
                      Select&& select)
{
    Difference d;
    for (OIIO::ImageBuf::ConstIterator<float> p(fogAlpha); !p.done(); ++p)
        if (select(p[0])) {
            for (int c = 0; c < 3; ++c) {
                const double e = std::abs(a.getchannel(p.x(), p.y(), 0, c) - b.getchannel(p.x(), p.y(), 0, c));
                d.mean += e;
                d.largest = std::max(d.largest, e);
            }
            ++d.pixels;
        }
    d.mean /= std::max(1, 3 * d.pixels);
    return d;
}

TEST(VolumeRefocus, FogAndSurfacesRefocusedDeepDifferAtTheFogsEdgeFromTheComposite)
{
    const FogAndSurfaces scene = renderFogAndSurfaces(64);
    std::string error;
    // Focused on the sphere (290 mm): the puff at ~470 mm blurs over a circle of confusion of several pixels.
    const OIIO::ImageBuf deepRefocus = refocus(scene.merged, potmesilLens(2.8, 290.0), &error);
    if (!error.empty() && error.find("deep") != std::string::npos)
        GTEST_SKIP() << "focus::defocus does not take deep input yet (" << error << ")";
    ASSERT_TRUE(error.empty()) << error;
    const OIIO::ImageBuf flatRefocus = refocus(scene.composite, potmesilLens(2.8, 290.0), &error);
    ASSERT_TRUE(error.empty()) << error;
    // The band: where the fog is partly transparent, its edge; the clear: pixels the fog does not reach.
    const Difference band = difference(deepRefocus, flatRefocus, scene.fogAlpha,
                                       [](float a) { return a > 0.02f && a < 0.8f; });
    const Difference clear = difference(deepRefocus, flatRefocus, scene.fogAlpha, [](float a) { return a == 0.0f; });
    std::printf("deep vs flattened refocus at f/2.8: mean |difference| %.4f (largest %.3f) in the fog's edge band "
                "(%d px), %.4f where the fog does not reach (%d px)\n",
                band.mean, band.largest, band.pixels, clear.mean, clear.pixels);
    EXPECT_GT(band.pixels, 20);
    EXPECT_GT(band.mean, 0.01);

    // Through a pinhole-like aperture both give the composite back, so they agree.
    const OIIO::ImageBuf deepSharp = refocus(scene.merged, potmesilLens(1000.0, 290.0), &error);
    const OIIO::ImageBuf flatSharp = refocus(scene.composite, potmesilLens(1000.0, 290.0), &error);
    ASSERT_TRUE(error.empty()) << error;
    const Difference sharp = difference(deepSharp, flatSharp, scene.fogAlpha, [](float) { return true; });
    std::printf("deep vs flattened refocus at f/1000: largest |difference| %.2g over %d px\n", sharp.largest,
                sharp.pixels);
    EXPECT_LT(sharp.largest, 1e-3);
}

}  // namespace
