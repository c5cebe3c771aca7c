#include "focus/render.h"

#include <gtest/gtest.h>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <fstream>
#include <set>

#include "util/sampling.h"
#include "focus/image_io.h"
#include "focus/scene.h"
#include "test_support.h"

namespace {

using focus::test::scratchDir;
using focus::test::loadSample;
using focus::test::potmesilLens;

focus::Scene sceneFromJson(const std::string& json)
{
    const std::string path = scratchDir() + "/scene.json";
    std::ofstream(path) << json;
    focus::Scene scene;
    std::string error;
    EXPECT_TRUE(focus::loadScene(path, scene, &error)) << error;
    return scene;
}

/// The image as a float EXR file gives it back: every check runs on what a user's file holds.
OIIO::ImageBuf throughExr(const OIIO::ImageBuf& image)
{
    const std::string path = scratchDir() + "/image.exr";
    std::string error;
    EXPECT_TRUE(focus::writeImageAtomically(image, path, &error, "float")) << error;
    OIIO::ImageBuf back;
    EXPECT_TRUE(focus::readImage(path, back, &error)) << error;
    return back;
}

/// Per-channel RMS and mean of a − b over channels [0, channels).
struct Difference {
    double rms = 0.0, mean = 0.0;
};
Difference difference(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, int channels)
{
    double sum = 0.0, sum2 = 0.0;
    long long n = 0;
    for (OIIO::ImageBuf::ConstIterator<float> pa(a), pb(b); !pa.done(); ++pa, ++pb)
        for (int c = 0; c < channels; ++c, ++n) {
            const double d = double(pa[c]) - double(pb[c]);
            sum += d;
            sum2 += d * d;
        }
    return {std::sqrt(sum2 / double(n)), sum / double(n)};
}

double maxAbsDifference(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, int channels)
{
    OIIO::ROI roi = a.roi();
    roi.chend = channels;
    return OIIO::ImageBufAlgo::compare(a, b, 0.0f, 0.0f, roi).maxerror;
}

/// Nearest positive root of |o + t·d − c|² = r² (d need not be unit), or +inf.
double sphereDepth(const Imath::V3d& d, const Imath::V3d& c, double r)
{
    const double a = d.length2(), b = d.dot(c), k = c.length2() - r * r, disc = b * b - a * k;
    if (disc < 0)
        return INFINITY;
    const double t = (b - std::sqrt(disc)) / a;
    return t > 0 ? t : INFINITY;
}

TEST(Render, PinholeDepthIsTheAnalyticDepthOfAPlaneAndASphere)
{
    // A turned camera: worldToCamera (the file's) brings the shapes into camera space, where a pixel centre's
    // ray is (x, y, 1)·t and t is the planar depth the Z channel must hold.
    const focus::Scene scene = sceneFromJson(R"({
        "camera": {"position": [0.2, 0.5, -1], "lookAt": [0.6, 0.1, 4], "focalLength_mm": 35,
                   "sensorWidth_mm": 36, "width": 80, "height": 60},
        "materials": {"grey": {"albedo": 0.5}},
        "shapes": [{"type": "plane", "point": [0, -0.5, 0], "normal": [0, 1, 0.3], "material": "grey"},
                   {"type": "sphere", "centre": [0.5, 0.2, 3], "radius": 0.6, "material": "grey"}]})");
    OIIO::ImageBuf rendered;
    ASSERT_TRUE(focus::renderPinhole(rendered, scene)) << rendered.geterror();
    const OIIO::ImageBuf image = throughExr(rendered);
    const OIIO::ImageSpec& spec = image.spec();
    ASSERT_EQ(spec.channelnames, (std::vector<std::string>{"R", "G", "B", "A", "Z", "id"}));
    Imath::M44f worldToCamera;
    ASSERT_TRUE(spec.getattribute("worldToCamera", OIIO::TypeMatrix44, &worldToCamera));
    const Imath::M44d toCamera = focus::worldToCamera(scene.camera);  // the file's, in double precision
    EXPECT_TRUE(Imath::M44f(toCamera).equalWithAbsError(worldToCamera, 0.0f));
    Imath::V3d centre, planePoint, planeNormal;
    toCamera.multVecMatrix(scene.shapes[1].centre, centre);
    toCamera.multVecMatrix(scene.shapes[0].centre, planePoint);
    toCamera.multDirMatrix(scene.shapes[0].normal, planeNormal);
    const double f_px = double(spec.get_float_attribute("focalLength")) * spec.width
                        / double(spec.get_float_attribute("focus:sensorWidth"));
    int planePixels = 0, spherePixels = 0;
    for (int y = 0; y < spec.height; ++y)
        for (int x = 0; x < spec.width; ++x) {
            const Imath::V3d d((x + 0.5 - 0.5 * spec.width) / f_px, -(y + 0.5 - 0.5 * spec.height) / f_px, 1.0);
            const double tPlane = planeNormal.dot(planePoint) / planeNormal.dot(d);
            const double plane = tPlane > 0 ? tPlane : INFINITY, sphere = sphereDepth(d, centre, 0.6);
            const double expected = std::min(plane, sphere);
            const int expectedId = std::isinf(expected) ? 0 : sphere < plane ? 2 : 1;
            ASSERT_EQ(image.getchannel(x, y, 0, 5), float(expectedId)) << x << "," << y;
            if (expectedId == 0)
                continue;
            EXPECT_NEAR(image.getchannel(x, y, 0, 4), expected, 1e-6 * expected) << x << "," << y;
            (expectedId == 2 ? spherePixels : planePixels)++;
        }
    EXPECT_GT(spherePixels, 300);
    EXPECT_GT(planePixels, 300);
}

TEST(Render, TurnedBoxShowsItsNearEdgeAtTheAnalyticDepth)
{
    // A unit cube turned 45° about y faces the camera with a vertical edge, √½ in front of its centre; the
    // centre pixel of an odd-sized image looks straight at it, and the faces either side tilt away.
    const focus::Scene scene = sceneFromJson(R"({
        "camera": {"position": [0, 0, 0], "lookAt": [0, 0, 1], "focalLength_mm": 50, "sensorWidth_mm": 36,
                   "width": 33, "height": 33},
        "materials": {"grey": {"albedo": 0.5}},
        "shapes": [{"type": "box", "centre": [0, 0, 5], "size": [1, 1, 1], "rotate": [0, 45, 0],
                    "material": "grey"}]})");
    OIIO::ImageBuf image;
    ASSERT_TRUE(focus::renderPinhole(image, scene));
    const double f_px = 50.0 * 33 / 36;
    EXPECT_NEAR(image.getchannel(16, 16, 0, 4), 5.0 - std::sqrt(0.5), 1e-6);
    // One pixel to the right: the face through the edge at 45°, met where x = z·dx and z = 5 − √½ + x.
    const double dx = 1.0 / f_px;
    EXPECT_NEAR(image.getchannel(17, 16, 0, 4), (5.0 - std::sqrt(0.5)) / (1.0 - dx), 1e-6);
    EXPECT_EQ(image.getchannel(0, 0, 0, 5), 0.0f);  // the corner misses
}

TEST(Render, HeaderCarriesTheCamera)
{
    const focus::Scene scene = loadSample("edges.json");
    OIIO::ImageBuf rendered;
    focus::PinholeOptions size;
    size.width = 48, size.height = 32;
    ASSERT_TRUE(focus::renderPinhole(rendered, scene, size));
    const OIIO::ImageSpec spec = throughExr(rendered).spec();
    Imath::M44f toNDC;
    ASSERT_TRUE(spec.getattribute("worldToNDC", OIIO::TypeMatrix44, &toNDC));
    Imath::V3f ndc;
    toNDC.multVecMatrix(Imath::V3f(scene.camera.lookAt), ndc);
    EXPECT_NEAR(ndc.x, 0.5, 1e-6);
    EXPECT_NEAR(ndc.y, 0.5, 1e-6);
    EXPECT_FLOAT_EQ(spec.get_float_attribute("screenWindowWidth"), 36.0f / 50.0f);
    EXPECT_FLOAT_EQ(spec.get_float_attribute("pixelAspectRatio"), 1.0f);
    EXPECT_FLOAT_EQ(spec.get_float_attribute("focalLength"), 50.0f);
    EXPECT_FLOAT_EQ(spec.get_float_attribute("focus:sensorWidth"), 36.0f);
    EXPECT_EQ(spec.get_string_attribute("focus:sceneUnits"), "m");
}

TEST(Render, RegionRendersTheFramesPixels)
{
    const focus::Scene scene = loadSample("potmesil.json");
    focus::PinholeOptions options;
    options.width = options.height = 32;
    options.supersample = 2;
    OIIO::ImageBuf full, part;
    ASSERT_TRUE(focus::renderPinhole(full, scene, options));
    const OIIO::ROI region(8, 24, 4, 20);
    ASSERT_TRUE(focus::renderPinhole(part, scene, options, region));
    EXPECT_EQ(part.roi(), OIIO::ROI(8, 24, 4, 20, 0, 1, 0, 6));
    EXPECT_EQ(part.roi_full(), full.roi_full());
    OIIO::ImageBuf cut = OIIO::ImageBufAlgo::cut(full, region);
    cut.set_origin(8, 4);
    EXPECT_EQ(maxAbsDifference(cut, part, 6), 0.0);
    EXPECT_FALSE(focus::renderPinhole(part, scene, options, OIIO::ROI(20, 40, 0, 8)));
    EXPECT_NE(part.geterror().find("not inside"), std::string::npos);
}

TEST(Render, ThreadCountChangesNoPixel)
{
    const focus::Scene scene = loadSample("potmesil.json");
    focus::PinholeOptions pinhole;
    pinhole.width = pinhole.height = 64;
    pinhole.supersample = 2;
    focus::ThinLensOptions thinLens;
    thinLens.width = thinLens.height = 64;
    thinLens.samplesPerPixel = 8;
    const focus::Lens lens = potmesilLens(5.6, 550);
    OIIO::ImageBuf one, many;
    ASSERT_TRUE(focus::renderPinhole(one, scene, pinhole, {}, 1));
    ASSERT_TRUE(focus::renderPinhole(many, scene, pinhole, {}, 4));
    EXPECT_EQ(maxAbsDifference(one, many, 6), 0.0);
    ASSERT_TRUE(focus::renderThinLens(one, scene, lens, thinLens, {}, 1));
    ASSERT_TRUE(focus::renderThinLens(many, scene, lens, thinLens, {}, 4));
    EXPECT_EQ(maxAbsDifference(one, many, 4), 0.0);
}

/// Checks OpenEXR's tidy state: point samples (ZBack = Z), strictly front to back, alphas in (0, 1].
void expectTidy(const OIIO::ImageBuf& deep)
{
    const OIIO::DeepData& d = *deep.deepdata();
    for (int64_t p = 0; p < d.pixels(); ++p)
        for (int s = 0; s < d.samples(p); ++s) {
            ASSERT_EQ(d.deep_value(p, 4, s), d.deep_value(p, 5, s));
            ASSERT_GT(d.deep_value(p, 3, s), 0.0f);
            ASSERT_LE(d.deep_value(p, 3, s), 1.0f);
            if (s > 0) {
                ASSERT_LT(d.deep_value(p, 4, s - 1), d.deep_value(p, 4, s)) << "pixel " << p;
            }
        }
}

TEST(Render, FlattenedVisibleDeepIsThePinholeRender)
{
    // The edges scene: a semi-transparent pane, thin bars, a sphere and a plane; 3×3 rays a pixel.
    const focus::Scene scene = loadSample("edges.json");
    focus::DeepOptions options;
    options.width = 96;
    options.height = 64;
    options.supersample = 3;
    OIIO::ImageBuf deep, pinhole;
    ASSERT_TRUE(focus::renderDeep(deep, scene, options)) << deep.geterror();
    ASSERT_TRUE(focus::renderPinhole(pinhole, scene, options)) << pinhole.geterror();
    const OIIO::ImageBuf deepFile = throughExr(deep);
    ASSERT_TRUE(deepFile.deep());
    EXPECT_EQ(deepFile.spec().channelnames, (std::vector<std::string>{"R", "G", "B", "A", "Z", "ZBack"}));
    expectTidy(deepFile);
    size_t severalSamples = 0;
    for (int64_t p = 0; p < deepFile.deepdata()->pixels(); ++p)
        severalSamples += deepFile.deepdata()->samples(p) > 1 ? 1 : 0;
    EXPECT_GT(severalSamples, 500u);  // the pane, and both sides of every anti-aliased edge
    const OIIO::ImageBuf flat = OIIO::ImageBufAlgo::flatten(deepFile);
    EXPECT_LT(maxAbsDifference(flat, throughExr(pinhole), 4), 2e-6);
}

TEST(Render, AllHitsDeepKeepsHiddenSurfaces)
{
    // Potmesil's scene is opaque: a visible-only deep pixel holds one surface, while hits=all also keeps the
    // background sphere everywhere and the cube behind the small sphere.
    const focus::Scene scene = loadSample("potmesil.json");
    focus::DeepOptions options;
    options.width = options.height = 64;
    OIIO::ImageBuf visible, all, pinhole;
    ASSERT_TRUE(focus::renderDeep(visible, scene, options));
    options.hits = focus::DeepHits::All;
    ASSERT_TRUE(focus::renderDeep(all, scene, options));
    ASSERT_TRUE(focus::renderPinhole(pinhole, scene, options));
    const OIIO::ImageBuf allFile = throughExr(all);
    expectTidy(allFile);
    const OIIO::DeepData& v = *visible.deepdata();
    const OIIO::DeepData& a = *allFile.deepdata();
    int three = 0;
    for (int64_t p = 0; p < a.pixels(); ++p) {
        ASSERT_EQ(v.samples(p), 1);
        ASSERT_GE(a.samples(p), 1);
        const int x = int(p % 64), y = int(p / 64);
        EXPECT_EQ(a.deep_value(p, 4, 0), pinhole.getchannel(x, y, 0, 4));  // the front sample is the visible one
        three += a.samples(p) >= 3 ? 1 : 0;
    }
    EXPECT_GT(three, 20);
    // One ray per pixel: every coverage is nested, so the merged passes flatten to the pinhole render.
    EXPECT_LT(maxAbsDifference(OIIO::ImageBufAlgo::flatten(allFile), pinhole, 4), 2e-6);
}

/// Centroid and second moment of the energy of channel 0 in columns [x0, x1).
struct Spot {
    double cx = 0, cy = 0, meanRadius2 = 0;
};
Spot measureSpot(const OIIO::ImageBuf& image, int x0, int x1)
{
    double w = 0, sx = 0, sy = 0;
    for (int y = 0; y < image.spec().height; ++y)
        for (int x = x0; x < x1; ++x) {
            const double v = image.getchannel(x, y, 0, 0);
            w += v;
            sx += v * (x + 0.5);
            sy += v * (y + 0.5);
        }
    Spot spot{sx / w, sy / w, 0.0};
    for (int y = 0; y < image.spec().height; ++y)
        for (int x = x0; x < x1; ++x) {
            const double dx = x + 0.5 - spot.cx, dy = y + 0.5 - spot.cy;
            spot.meanRadius2 += image.getchannel(x, y, 0, 0) * (dx * dx + dy * dy) / w;
        }
    return spot;
}

TEST(Render, ThinLensSpreadsAPointIntoItsCircleOfConfusion)
{
    // Two small emitters, one behind the focus plane (2 m) and one in front (0.3 m), each 1.5 px in radius
    // through the pinhole; f/1.4 focused at 0.5 m. A uniform disc of diameter C has E[r²] = C²/8; the emitter's
    // own disc adds r²/2 and the pixel's box 1/6.
    const focus::Scene scene = sceneFromJson(R"({
        "camera": {"position": [0, 0, 0], "lookAt": [0, 0, 1], "focalLength_mm": 50, "sensorWidth_mm": 36,
                   "width": 128, "height": 64},
        "materials": {"glow": {"emission": 100}},
        "shapes": [{"type": "sphere", "centre": [-0.3, 0, 2], "radius": 0.016875, "material": "glow"},
                   {"type": "sphere", "centre": [0.045, 0, 0.3], "radius": 0.00253125, "material": "glow"}]})");
    focus::Lens lens;
    lens.focalLength_mm = 50;
    lens.sensorWidth_mm = 36;
    lens.fNumber = 1.4;
    lens.focusDistance_mm = 500;
    focus::ThinLensOptions options;
    options.samplesPerPixel = 256;
    OIIO::ImageBuf image;
    ASSERT_TRUE(focus::renderThinLens(image, scene, lens, options)) << image.geterror();
    const double f_px = 50.0 * 128 / 36;
    const double emitterRadius_px = f_px * 0.016875 / 2.0;
    const struct {
        double depth_mm;
        int x0, x1;
        double expectedCx;
    } cases[] = {{2000, 0, 64, 64 - f_px * 0.15}, {300, 64, 128, 64 + f_px * 0.15}};
    for (const auto& c : cases) {
        const Spot spot = measureSpot(image, c.x0, c.x1);
        const double measured = std::sqrt(8.0 * (spot.meanRadius2 - 0.5 * emitterRadius_px * emitterRadius_px - 1.0 / 6.0));
        const double expected = focus::circleOfConfusion_px(lens, c.depth_mm, 128);
        EXPECT_GT(expected, 8.0);
        EXPECT_NEAR(measured, expected, 0.5) << "emitter at " << c.depth_mm << " mm";
        EXPECT_NEAR(spot.cx, c.expectedCx, 0.1);
        EXPECT_NEAR(spot.cy, 32.0, 0.1);
    }
}

TEST(Render, ThinLensWithATinyApertureIsThePinholeRender)
{
    // f/10000: the circle of confusion is a thousandth of a pixel. What is left is the difference between two
    // estimates of each pixel's area integral (64 jittered rays against 64 multi-jittered ones).
    const focus::Scene scene = loadSample("potmesil.json");
    focus::PinholeOptions pinholeOptions;
    pinholeOptions.width = pinholeOptions.height = 64;
    pinholeOptions.supersample = 8;
    focus::ThinLensOptions thinLensOptions;
    thinLensOptions.width = thinLensOptions.height = 64;
    thinLensOptions.samplesPerPixel = 64;
    OIIO::ImageBuf pinhole, thinLens;
    ASSERT_TRUE(focus::renderPinhole(pinhole, scene, pinholeOptions));
    ASSERT_TRUE(focus::renderThinLens(thinLens, scene, potmesilLens(1e4, 550), thinLensOptions));
    const Difference d = difference(throughExr(thinLens), throughExr(pinhole), 4);
    EXPECT_LT(d.rms, 0.004);
    EXPECT_LT(std::abs(d.mean), 0.0005);
}

TEST(Render, ThinLensSeedsDifferByNoiseFallingWithSamples)
{
    // Two seeds' difference is twice the variance of one render; with stratified samples it falls at least as
    // fast as 1/√spp (a factor 2 from 16 to 64 rays a pixel) and has no mean.
    const focus::Scene scene = loadSample("potmesil.json");
    const focus::Lens lens = potmesilLens(5.6, 550);
    auto seedDifference = [&](int spp) {
        focus::ThinLensOptions options;
        options.width = options.height = 64;
        options.samplesPerPixel = spp;
        OIIO::ImageBuf a, b;
        options.seed = 1;
        EXPECT_TRUE(focus::renderThinLens(a, scene, lens, options));
        options.seed = 2;
        EXPECT_TRUE(focus::renderThinLens(b, scene, lens, options));
        return difference(a, b, 4);
    };
    const Difference d16 = seedDifference(16), d64 = seedDifference(64);
    EXPECT_GT(d16.rms, 0.0);
    EXPECT_GT(d16.rms / d64.rms, 1.7);
    EXPECT_LT(std::abs(d64.mean), 3.0 * d64.rms / 64.0);  // 3 standard errors over 64·64 pixels
}

TEST(Render, ThinLensRefusesALensThatIsNotTheCamera)
{
    const focus::Scene scene = loadSample("potmesil.json");
    focus::Lens lens = potmesilLens(5.6, 550);
    lens.focalLength_mm = 50;
    OIIO::ImageBuf image;
    EXPECT_FALSE(focus::renderThinLens(image, scene, lens));
    EXPECT_NE(image.geterror().find("focal length 50 mm"), std::string::npos) << image.geterror();
    lens = potmesilLens(5.6, 550);
    lens.sceneUnits = focus::LengthUnit::Metre;
    EXPECT_NE(focus::lensMismatch(lens, scene).find("scene units (m)"), std::string::npos);
    EXPECT_EQ(focus::lensMismatch(potmesilLens(5.6, 550), scene), "");
}

TEST(Render, CorrelatedMultiJitterIsStratified)
{
    // Each of the n columns and n rows of width 1/n holds one sample, and each of the √n × √n cells one.
    for (int n : {16, 64}) {
        const int m = int(std::sqrt(n));
        std::set<int> columns, rows, cells;
        for (int s = 0; s < n; ++s) {
            const Imath::V2d u = focus::detail::correlatedMultiJitter(s, n, 12345u);
            columns.insert(int(u.x * n));
            rows.insert(int(u.y * n));
            cells.insert(int(u.x * m) * m + int(u.y * m));
        }
        EXPECT_EQ(int(columns.size()), n);
        EXPECT_EQ(int(rows.size()), n);
        EXPECT_EQ(int(cells.size()), n);
    }
}

}  // namespace
