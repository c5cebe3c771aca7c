#include "focus/camera.h"
#include "focus/defocus.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <thread>

#include "defocus_helpers.h"
#include "test_support.h"
#include "test_support.h"

namespace {

using focus::test::makeImage;
using focus::test::scratchDir;
using focus::test::writeExr;

focus::Lens testLens() { return focus::test::smallFilmLens(); }

using focus::test::depthForCocRadius;

const std::vector<std::string> kRgbaz = {"R", "G", "B", "A", "Z"};

/// An RGBA + Z image: rgba(x, y) and depth(x, y) in metres.
OIIO::ImageBuf makeScene(int width, int height, const std::function<std::array<float, 4>(int, int)>& rgba,
                         const std::function<float(int, int)>& depth)
{
    OIIO::ImageBuf buf = makeImage(width, height, kRgbaz);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const std::array<float, 4> c = rgba(x, y);
            const float pixel[5] = {c[0], c[1], c[2], c[3], depth(x, y)};
            buf.setpixel(x, y, pixel);
        }
    return buf;
}

std::function<std::array<float, 4>(int, int)> randomColours(unsigned seed)
{
    auto rng = std::make_shared<std::mt19937>(seed);
    return [rng](int, int) {
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        return std::array<float, 4>{u(*rng), u(*rng), u(*rng), u(*rng)};
    };
}

std::function<std::array<float, 4>(int, int)> brightPixel(int bx, int by)
{
    return [=](int x, int y) {
        return x == bx && y == by ? std::array<float, 4>{1, 1, 1, 1} : std::array<float, 4>{0, 0, 0, 0};
    };
}

std::function<float(int, int)> constantDepth(double depth_m)
{
    return [=](int, int) { return float(depth_m); };
}

/// `buf` written to an EXR and read back, as a real input arrives.
OIIO::ImageBuf throughExr(const OIIO::ImageBuf& buf)
{
    const std::string path = scratchDir() + "/image.exr";
    writeExr(buf, path);
    OIIO::ImageBuf read(path);
    EXPECT_TRUE(read.read(0, 0, true, OIIO::TypeFloat)) << read.geterror();
    return read;
}

std::vector<float> pixelsOf(const OIIO::ImageBuf& buf)
{
    std::vector<float> pixels(buf.roi().npixels() * size_t(buf.nchannels()));
    EXPECT_TRUE(buf.get_pixels(buf.roi(), OIIO::TypeFloat, pixels.data()));
    return pixels;
}

/// Eq. 22's processor: these tests pin the paper's normalised scatter (the layered one has tests of its own).
focus::DefocusOptions optionsFor(focus::PsfKind kind)
{
    focus::DefocusOptions options;
    options.method = focus::DefocusMethod::Potmesil;
    options.psf.kind = kind;
    options.psf.blades = 5;
    return options;
}

/// Runs defocus on `src` after an EXR round trip, and round-trips the result too.
OIIO::ImageBuf defocused(const OIIO::ImageBuf& src, const focus::DefocusOptions& options, int nthreads = 0,
                         const focus::Lens& lens = testLens())
{
    OIIO::ImageBuf dst;
    EXPECT_TRUE(focus::defocus(dst, throughExr(src), lens, options, {}, nthreads)) << dst.geterror();
    return throughExr(dst);
}

/// The bank defocus() builds for an image whose |CoC radii| span [r0, r1] (the same ladder, by construction).
focus::PsfBank bankFor(const focus::DefocusOptions& options, double r0, double r1, int outputWidth)
{
    std::string error;
    std::shared_ptr<const focus::Psf> psf = focus::makePsf(options.psf, testLens(), outputWidth, &error);
    EXPECT_TRUE(psf) << error;
    focus::PsfBankOptions bank = options.bank;
    bank.subpixelPhases = options.supersample;
    return focus::PsfBank::build(psf, std::min(r0, r1), std::max(r0, r1), bank);
}

double radiusAt(double depth_m, int inputWidth, int supersample = 1)
{
    return focus::sampleCocRadius_px(testLens(), float(depth_m), inputWidth, supersample);
}

TEST(Defocus, ZeroCocGivesBackTheInputExactly)
{
    const OIIO::ImageBuf src = makeScene(37, 29, randomColours(1), constantDepth(2.0));
    const OIIO::ImageBuf dst = defocused(src, optionsFor(focus::PsfKind::Disc));
    ASSERT_EQ(dst.spec().width, 37);
    ASSERT_EQ(dst.spec().height, 29);
    const std::vector<float> in = pixelsOf(src), out = pixelsOf(dst);
    ASSERT_EQ(in.size(), out.size());
    for (size_t i = 0; i < in.size(); ++i)
        EXPECT_EQ(in[i], out[i]) << "float " << i;
}

TEST(Defocus, BrightPixelReproducesTheTable)
{
    const int W = 61, c = 30;
    for (focus::PsfKind kind : {focus::PsfKind::Disc, focus::PsfKind::Gaussian, focus::PsfKind::Airy,
                                focus::PsfKind::Blades, focus::PsfKind::Lommel})
        for (double radius : {0.7, 2.5, 6.2}) {
            SCOPED_TRACE(std::string(focus::psfKindName(kind)) + " radius " + std::to_string(radius));
            focus::DefocusOptions options = optionsFor(kind);
            options.normalize = false;
            const double depth = depthForCocRadius(testLens(), radius, W);
            const OIIO::ImageBuf dst = defocused(makeScene(W, W, brightPixel(c, c), constantDepth(depth)), options);
            const double r = std::abs(radiusAt(depth, W));
            const focus::PsfBank bank = bankFor(options, r, r, W);
            const focus::PsfTable& table = bank.table(0);
            ASSERT_LT(table.radius, c);
            for (int y = 0; y < W; ++y)
                for (int x = 0; x < W; ++x) {
                    const int dx = x - c, dy = y - c;
                    const bool inside = std::abs(dx) <= table.radius && std::abs(dy) <= table.radius;
                    EXPECT_EQ(dst.getchannel(x, y, 0, 0), inside ? table.at(dx, dy) : 0.0f) << x << "," << y;
                }
        }
}

TEST(Defocus, LinearInterpolationBlendsTheTwoNearestTables)
{
    const int W = 61, c = 30;
    const focus::Lens lens = testLens();
    const double zNear = depthForCocRadius(lens, 1.5, W), zFar = depthForCocRadius(lens, 5.0, W);
    const double zMid = depthForCocRadius(lens, 3.37, W);
    auto depth = [&](int x, int y) { return float(x == c && y == c ? zMid : x == 0 && y == 0 ? zFar : zNear); };
    for (focus::PsfKind kind : {focus::PsfKind::Disc, focus::PsfKind::Gaussian}) {
        focus::DefocusOptions options = optionsFor(kind);
        options.normalize = false;
        options.bank.interpolation = focus::TableInterpolation::Linear;
        options.bank.maxNeighbourDifference = 0.2;  // coarse, so the weights matter
        const OIIO::ImageBuf dst = defocused(makeScene(W, W, brightPixel(c, c), depth), options);
        const focus::PsfBank bank = bankFor(options, std::abs(radiusAt(zNear, W)), std::abs(radiusAt(zFar, W)), W);
        const auto entries = bank.lookup(std::abs(radiusAt(zMid, W)));
        ASSERT_TRUE(entries[1].table);
        ASSERT_GT(entries[1].weight, 0.0f);
        const int reach = std::max(entries[0].table->radius, entries[1].table->radius);
        for (int dy = -reach; dy <= reach; ++dy)
            for (int dx = -reach; dx <= reach; ++dx) {
                float expected = 0.0f;
                for (const auto& e : entries)
                    if (std::abs(dx) <= e.table->radius && std::abs(dy) <= e.table->radius)
                        expected += e.table->at(dx, dy) * e.weight;
                EXPECT_NEAR(dst.getchannel(c + dx, c + dy, 0, 0), expected, 1e-7f) << dx << "," << dy;
            }
    }
}

/// Σ_q v(q) · T(p − q) by direct loops: the scatter of eq. 22 for one table, away from the borders.
float directConvolution(const OIIO::ImageBuf& src, const focus::PsfTable& t, int x, int y, int channel)
{
    double sum = 0.0;
    for (int dy = -t.radius; dy <= t.radius; ++dy)
        for (int dx = -t.radius; dx <= t.radius; ++dx)
            sum += double(src.getchannel(x - dx, y - dy, 0, channel)) * t.at(dx, dy);
    return float(sum);
}

TEST(Defocus, ConstantDepthPlaneIsAConvolutionWithItsTable)
{
    const int W = 48, H = 40;
    for (focus::PsfKind kind : {focus::PsfKind::Disc, focus::PsfKind::Blades}) {
        SCOPED_TRACE(focus::psfKindName(kind));
        const double depth = depthForCocRadius(testLens(), kind == focus::PsfKind::Disc ? 3.3 : 2.6, W);
        const OIIO::ImageBuf src = makeScene(W, H, randomColours(2), constantDepth(depth));
        const focus::DefocusOptions options = optionsFor(kind);
        const OIIO::ImageBuf dst = defocused(src, options);
        const double r = std::abs(radiusAt(depth, W));
        const focus::PsfBank bank = bankFor(options, r, r, W);
        const focus::PsfTable& table = bank.table(0);
        const int m = table.radius;
        for (int y = m; y < H - m; ++y)
            for (int x = m; x < W - m; ++x)
                for (int ch = 0; ch < 4; ++ch)
                    EXPECT_NEAR(dst.getchannel(x, y, 0, ch), directConvolution(src, table, x, y, ch), 1e-5f)
                        << x << "," << y << " channel " << ch;
    }
}

double channelSum(const OIIO::ImageBuf& buf, int channel)
{
    double sum = 0.0;
    for (int y = buf.roi().ybegin; y < buf.roi().yend; ++y)
        for (int x = buf.roi().xbegin; x < buf.roi().xend; ++x)
            sum += buf.getchannel(x, y, 0, channel);
    return sum;
}

/// Colours only at least `margin` px inside the border, so every footprint that carries light stays inside.
std::function<std::array<float, 4>(int, int)> framedColours(int width, int height, int margin)
{
    auto colours = randomColours(3);
    return [=](int x, int y) {
        const bool inside = x >= margin && y >= margin && x < width - margin && y < height - margin;
        return inside ? colours(x, y) : std::array<float, 4>{0, 0, 0, 0};
    };
}

TEST(Defocus, FluxIsConservedWithoutNormalisation)
{
    const int W = 64, H = 56;
    const focus::Lens lens = testLens();
    auto rng = std::make_shared<std::mt19937>(4);
    const double zNear = depthForCocRadius(lens, -6.0, W), zFar = depthForCocRadius(lens, 5.0, W);
    auto depth = [=](int, int) { return std::uniform_real_distribution<float>(float(zNear), float(zFar))(*rng); };
    const OIIO::ImageBuf src = makeScene(W, H, framedColours(W, H, 9), depth);
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Blades);
    options.normalize = false;
    focus::DefocusStats stats;
    options.stats = &stats;
    const OIIO::ImageBuf dst = defocused(src, options);
    ASSERT_LE(stats.maxCocDiameter_px / 2.0 + 1.5, 9.0) << "footprints must stay inside for this test";
    for (int ch = 0; ch < 4; ++ch)
        EXPECT_NEAR(channelSum(dst, ch), channelSum(src, ch), 1e-5 * channelSum(src, ch)) << "channel " << ch;
}

TEST(Defocus, FluxIsConservedWhenNormalisingAConstantDepthPlane)
{
    const int W = 60, H = 50;
    const double depth = depthForCocRadius(testLens(), 4.4, W);
    const OIIO::ImageBuf src = makeScene(W, H, framedColours(W, H, 2 * 6 + 2), constantDepth(depth));
    const OIIO::ImageBuf dst = defocused(src, optionsFor(focus::PsfKind::Disc));
    for (int ch = 0; ch < 4; ++ch)
        EXPECT_NEAR(channelSum(dst, ch), channelSum(src, ch), 1e-5 * channelSum(src, ch)) << "channel " << ch;
}

/// Planes and discs at several depths on both sides of the focus plane.
OIIO::ImageBuf layeredScene(int width, int height, int supersample)
{
    const focus::Lens lens = testLens();
    const double zBack = depthForCocRadius(lens, 3.0, width, supersample);
    const double zFront = depthForCocRadius(lens, -4.5, width, supersample);
    auto depth = [=](int x, int y) {
        const double dx = x - 0.4 * width, dy = y - 0.5 * height;
        if (dx * dx + dy * dy < 0.04 * width * width)
            return float(zFront);
        return float(x < width / 3 ? 2.0 : x < 2 * width / 3 ? 0.5 * (2.0 + zBack) : zBack);
    };
    return makeScene(width, height, randomColours(5), depth);
}

TEST(Defocus, ResultDoesNotDependOnTheThreadCount)
{
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Blades);
    options.supersample = 2;
    options.bank.interpolation = focus::TableInterpolation::Linear;
    const OIIO::ImageBuf src = layeredScene(96, 80, 2);
    const std::vector<float> one = pixelsOf(defocused(src, options, 1));
    for (int nthreads : {2, 4}) {
        const std::vector<float> many = pixelsOf(defocused(src, options, nthreads));
        ASSERT_EQ(one.size(), many.size());
        EXPECT_EQ(std::memcmp(one.data(), many.data(), one.size() * sizeof(float)), 0) << nthreads << " threads";
    }
}

TEST(Defocus, SupersampleHalvesTheSizeAndBoxFiltersAtZeroCoc)
{
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Disc);
    options.supersample = 2;
    const OIIO::ImageBuf src = makeScene(64, 48, randomColours(6), constantDepth(2.0));
    const OIIO::ImageBuf dst = defocused(src, options);
    ASSERT_EQ(dst.spec().width, 32);
    ASSERT_EQ(dst.spec().height, 24);
    EXPECT_EQ(dst.spec().full_width, 32);
    EXPECT_EQ(dst.spec().full_height, 24);
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 32; ++x) {
            for (int ch = 0; ch < 4; ++ch) {
                const float box = (src.getchannel(2 * x, 2 * y, 0, ch) + src.getchannel(2 * x + 1, 2 * y, 0, ch)
                                   + src.getchannel(2 * x, 2 * y + 1, 0, ch)
                                   + src.getchannel(2 * x + 1, 2 * y + 1, 0, ch))
                                  / 4.0f;
                EXPECT_FLOAT_EQ(dst.getchannel(x, y, 0, ch), box) << x << "," << y << " channel " << ch;
            }
            EXPECT_EQ(dst.getchannel(x, y, 0, 4), 2.0f);
        }
}

TEST(Defocus, SupersampleNeedsSizesThatDivide)
{
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Disc);
    options.supersample = 2;
    OIIO::ImageBuf dst;
    EXPECT_FALSE(focus::defocus(dst, makeScene(63, 48, randomColours(7), constantDepth(2.0)), testLens(), options));
    const std::string dstError = dst.geterror();
    EXPECT_NE(dstError.find("multiples of 2"), std::string::npos) << dstError;
}

/// out(c + d) of a bright sample at input (bx, by) of an image of `size`² samples, at signed CoC radius `radius`.
OIIO::ImageBuf brightSampleAt(int size, int bx, int by, double radius, int supersample)
{
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Blades);
    options.supersample = supersample;
    options.normalize = false;
    const double depth = depthForCocRadius(testLens(), radius, size, supersample);
    return defocused(makeScene(size, size, brightPixel(bx, by), constantDepth(depth)), options);
}

TEST(Defocus, BladesAreRotatedHalfATurnInFrontOfFocus)
{
    // A real lens images a point before the focus plane through the iris turned by 180° (T'_o(d) = T_{−o}(−d)).
    const int c = 20, reach = 6;
    struct Case {
        int supersample, behindX, frontX;
    };
    // With two phases the front sample at offset −¼ px mirrors the behind sample at +¼ px of the same pixel.
    for (const Case& k : {Case{1, c, c}, Case{2, 2 * c + 1, 2 * c}}) {
        SCOPED_TRACE("supersample " + std::to_string(k.supersample));
        const int size = 41 * k.supersample;
        const OIIO::ImageBuf behind = brightSampleAt(size, k.behindX, k.behindX, 3.5, k.supersample);
        const OIIO::ImageBuf front = brightSampleAt(size, k.frontX, k.frontX, -3.5, k.supersample);
        float asymmetry = 0.0f;
        for (int dy = -reach; dy <= reach; ++dy)
            for (int dx = -reach; dx <= reach; ++dx) {
                EXPECT_NEAR(front.getchannel(c + dx, c + dy, 0, 0), behind.getchannel(c - dx, c - dy, 0, 0), 1e-6f);
                asymmetry = std::max(asymmetry, std::abs(behind.getchannel(c + dx, c + dy, 0, 0)
                                                         - behind.getchannel(c - dx, c - dy, 0, 0)));
            }
        EXPECT_GT(asymmetry, 1e-3f) << "a five-bladed iris has no point symmetry";
    }
}

TEST(Defocus, FrontObjectOverBackPlaneStaysInRange)
{
    const int W = 64;
    const focus::Lens lens = testLens();
    const double zBack = depthForCocRadius(lens, 2.0, W), zFront = depthForCocRadius(lens, -6.0, W);
    auto inObject = [](int x, int y) { return (x - 32) * (x - 32) + (y - 32) * (y - 32) < 100; };
    auto rgba = [&](int x, int y) {
        return inObject(x, y) ? std::array<float, 4>{1.0f, 0.5f, 0.0f, 1.0f}
                              : std::array<float, 4>{0.2f, 0.3f, 0.4f, 0.5f};
    };
    auto depth = [&](int x, int y) { return float(inObject(x, y) ? zFront : zBack); };
    const OIIO::ImageBuf dst = defocused(makeScene(W, W, rgba, depth), optionsFor(focus::PsfKind::Airy));
    for (int y = 0; y < W; ++y)
        for (int x = 0; x < W; ++x) {
            for (int ch = 0; ch < 4; ++ch)
                ASSERT_TRUE(std::isfinite(dst.getchannel(x, y, 0, ch))) << x << "," << y;
            const float alpha = dst.getchannel(x, y, 0, 3);
            EXPECT_GE(alpha, 0.5f - 1e-5f);
            EXPECT_LE(alpha, 1.0f + 1e-5f);
            EXPECT_GE(dst.getchannel(x, y, 0, 0), 0.2f - 1e-5f);
            EXPECT_LE(dst.getchannel(x, y, 0, 0), 1.0f + 1e-5f);
        }
    // The front object's blur spills over the back plane just outside its silhouette.
    EXPECT_GT(dst.getchannel(32 + 11, 32, 0, 0), 0.3f);
    EXPECT_LT(dst.getchannel(32 + 11, 32, 0, 0), 0.95f);
}

TEST(Defocus, EveryMethodKeepsTheOverscan)
{
    // A 40 x 32 display window inside a 48 x 40 data window (4 px of overscan a side), two depths.
    const int displayWidth = 40;
    const focus::Lens lens = testLens();
    const double zNear = depthForCocRadius(lens, -3.0, displayWidth), zFar = depthForCocRadius(lens, 2.0, displayWidth);
    OIIO::ImageBuf scene =
        makeScene(48, 40, randomColours(3), [&](int x, int) { return float(x < 24 ? zNear : zFar); });
    scene.set_origin(-4, -4);
    scene.set_full(0, displayWidth, 0, 32, 0, 1);
    std::vector<OIIO::ImageBuf> outputs;
    for (focus::DefocusMethod method :
         {focus::DefocusMethod::Fft, focus::DefocusMethod::Layered, focus::DefocusMethod::Potmesil}) {
        SCOPED_TRACE(focus::defocusMethodName(method));
        focus::DefocusOptions options;
        options.method = method;
        outputs.push_back(defocused(scene, options));
        const OIIO::ImageBuf& out = outputs.back();
        EXPECT_EQ(out.roi().xbegin, -4);
        EXPECT_EQ(out.roi().xend, 44);
        EXPECT_EQ(out.roi().ybegin, -4);
        EXPECT_EQ(out.roi().yend, 36);
        EXPECT_EQ(out.roi_full().xbegin, 0);
        EXPECT_EQ(out.roi_full().xend, displayWidth);
        EXPECT_EQ(out.roi_full().yend, 32);
        // The overscan is refocused as the rest: the near half's blur reaches its corner.
        EXPECT_GT(out.getchannel(-4, -4, 0, 3), 0.1f);
        EXPECT_NE(out.getchannel(-4, -4, 0, 0), scene.getchannel(-4, -4, 0, 0));
    }
    const OIIO::ROI rgba(-4, 44, -4, 36, 0, 1, 0, 4);
    EXPECT_LT(OIIO::ImageBufAlgo::compare(outputs[0], outputs[1], 0.0f, 0.0f, rgba).maxerror, 1e-3);
}

TEST(Defocus, MissingDepthChannelIsAnErrorNamingTheChannels)
{
    OIIO::ImageBuf src = makeImage(8, 8, {"R", "G", "B", "A"});
    OIIO::ImageBuf dst;
    EXPECT_FALSE(focus::defocus(dst, src, testLens(), optionsFor(focus::PsfKind::Disc)));
    const std::string error = dst.geterror();
    EXPECT_NE(error.find("Z or depth.Z"), std::string::npos) << error;
    EXPECT_NE(error.find("R, G, B, A"), std::string::npos) << error;

    focus::DefocusOptions options = optionsFor(focus::PsfKind::Disc);
    options.depthChannel = "P.z";
    OIIO::ImageBuf dst2;
    EXPECT_FALSE(focus::defocus(dst2, makeScene(8, 8, randomColours(8), constantDepth(2.0)), testLens(), options));
    const std::string error2 = dst2.geterror();
    EXPECT_NE(error2.find("\"P.z\""), std::string::npos) << error2;
    EXPECT_NE(error2.find("R, G, B, A, Z"), std::string::npos) << error2;
}

TEST(Defocus, DepthDotZIsFoundWhenThereIsNoZ)
{
    OIIO::ImageBuf src = makeImage(9, 7, {"R", "G", "B", "depth.Z"});
    OIIO::ImageBufAlgo::fill(src, {0.5f, 0.25f, 0.125f, 3.0f});
    OIIO::ImageBuf dst;
    ASSERT_TRUE(focus::defocus(dst, throughExr(src), testLens(), optionsFor(focus::PsfKind::Gaussian)))
        << dst.geterror();
    EXPECT_EQ(dst.getchannel(4, 3, 0, 3), 3.0f);                      // depth is carried, not spread
    EXPECT_NEAR(dst.getchannel(4, 3, 0, 0), 0.5f, 1e-6f);             // a constant stays constant (eq. 22)
}

TEST(Defocus, UnusableDepthsAreSkippedAndCounted)
{
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const float bad[] = {nan, 0.0f, -1.0f, inf};
    const double z = depthForCocRadius(testLens(), 2.0, 32);
    auto depth = [&](int x, int y) { return y == 5 && x < 4 ? bad[x] : float(z); };
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Disc);
    focus::DefocusStats stats;
    options.stats = &stats;
    const OIIO::ImageBuf dst = defocused(makeScene(32, 24, randomColours(9), depth), options);
    EXPECT_EQ(stats.skippedSamples, 4);
    EXPECT_EQ(stats.samples, 32 * 24 - 4);
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 32; ++x)
            for (int ch = 0; ch < 4; ++ch)
                ASSERT_TRUE(std::isfinite(dst.getchannel(x, y, 0, ch))) << x << "," << y << " channel " << ch;
    EXPECT_TRUE(std::isnan(dst.getchannel(0, 5, 0, 4)));  // the depth itself is carried as it was
}

TEST(Defocus, IdChannelsAreCarriedFromTheNearestSample)
{
    OIIO::ImageBuf src = makeImage(20, 16, {"R", "G", "B", "A", "Z", "id"});
    const double z = depthForCocRadius(testLens(), 3.0, 20);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 20; ++x) {
            const float pixel[6] = {float(x % 3), 0.5f, 0.25f, 1.0f, float(z), float(x + 100 * y)};
            src.setpixel(x, y, pixel);
        }
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Disc);
    options.supersample = 2;
    const OIIO::ImageBuf dst = defocused(src, options);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 10; ++x) {
            EXPECT_EQ(dst.getchannel(x, y, 0, 5), float(2 * x + 100 * 2 * y));
            EXPECT_EQ(dst.getchannel(x, y, 0, 4), float(z));
        }
}

TEST(Defocus, PerChannelWavelengthsUseABankEach)
{
    const int W = 41, c = 20;
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Lommel);
    options.channelWavelengths_nm = {610.0, 550.0, 465.0};
    options.normalize = false;
    const double depth = depthForCocRadius(testLens(), 1.2, W);
    const OIIO::ImageBuf dst = defocused(makeScene(W, W, brightPixel(c, c), constantDepth(depth)), options);
    const double r = std::abs(radiusAt(depth, W));
    const double wavelengths[4] = {610.0, 550.0, 465.0, 550.0};  // A takes the default wavelength
    for (int ch = 0; ch < 4; ++ch) {
        focus::DefocusOptions single = options;
        single.psf.wavelength_nm = wavelengths[ch];
        const focus::PsfBank bank = bankFor(single, r, r, W);
        const focus::PsfTable& t = bank.table(0);
        for (int dy = -t.radius; dy <= t.radius; ++dy)
            for (int dx = -t.radius; dx <= t.radius; ++dx)
                EXPECT_EQ(dst.getchannel(c + dx, c + dy, 0, ch), t.at(dx, dy)) << "channel " << ch;
    }
    EXPECT_NE(dst.getchannel(c, c, 0, 0), dst.getchannel(c, c, 0, 2)) << "red and blue diffract differently";

    focus::DefocusOptions disc = optionsFor(focus::PsfKind::Disc);
    disc.channelWavelengths_nm = {610.0, 550.0, 465.0};
    OIIO::ImageBuf refused;
    EXPECT_FALSE(focus::defocus(refused, makeScene(8, 8, randomColours(10), constantDepth(2.0)), testLens(), disc));
    const std::string refusedError = refused.geterror();
    EXPECT_NE(refusedError.find("lommel"), std::string::npos) << refusedError;
}

TEST(Defocus, RoiComputesTheSamePixelsAsTheWholeImage)
{
    const OIIO::ImageBuf src = layeredScene(60, 44, 1);
    const focus::DefocusOptions options = optionsFor(focus::PsfKind::Disc);
    OIIO::ImageBuf whole, part;
    ASSERT_TRUE(focus::defocus(whole, src, testLens(), options));
    const OIIO::ROI roi(13, 41, 7, 30);
    ASSERT_TRUE(focus::defocus(part, src, testLens(), options, roi));
    for (int y = roi.ybegin; y < roi.yend; ++y)
        for (int x = roi.xbegin; x < roi.xend; ++x)
            for (int ch = 0; ch < 5; ++ch)
                EXPECT_EQ(part.getchannel(x, y, 0, ch), whole.getchannel(x, y, 0, ch));
}

TEST(Defocus, RefusesABadLensAndDepthsInTheWrongUnits)
{
    focus::Lens lens = testLens();
    lens.fNumber = 0.0;
    OIIO::ImageBuf dst;
    EXPECT_FALSE(focus::defocus(dst, makeScene(8, 8, randomColours(11), constantDepth(2.0)), lens,
                                optionsFor(focus::PsfKind::Disc)));
    const std::string dstError = dst.geterror();
    EXPECT_NE(dstError.find("f-number"), std::string::npos) << dstError;

    // Depths in metres read as millimetres: 2 mm is inside the focal length, a circle far wider than the frame.
    lens = testLens();
    lens.sceneUnits = focus::LengthUnit::Millimetre;
    OIIO::ImageBuf dst2;
    EXPECT_FALSE(focus::defocus(dst2, makeScene(8, 8, randomColours(12), constantDepth(2.0)), lens,
                                optionsFor(focus::PsfKind::Disc)));
    const std::string dst2Error = dst2.geterror();
    EXPECT_NE(dst2Error.find("units"), std::string::npos) << dst2Error;
}

TEST(Defocus, DataChannelNames)
{
    for (const char* name : {"Z", "depth.Z", "ZBack", "id", "objectId", "object_id", "matte.ID", "CryptoObject00.R",
                             // Blender (view layer "main"), Arnold, RenderMan, Nuke
                             "main.IndexOB.X", "main.IndexMA.X", "main.Depth.Z", "main.Normal.X", "main.Vector.Z",
                             "main.UV.U", "main.Position.Y", "main.Mist.Z", "N.X", "P.Y", "Pref.Z", "motionvector.R",
                             "crypto_object00.A", "Nn.x", "dPdtime.y", "st.s", "cpuTime", "forward.u", "backward.v",
                             "uv.v", "Normal", "P"})
        EXPECT_TRUE(focus::isDataChannel(name)) << name;
    for (const char* name : {"R", "G", "B", "A", "diffuse.R", "Y", "rgba.A", "main.Combined.R", "main.Combined.A",
                             "main.DiffCol.G", "specular.B", "mask.A", "emission.R", "AR", "main.Shadow.R"})
        EXPECT_FALSE(focus::isDataChannel(name)) << name;
}

TEST(Defocus, ADataListOfOnesOwnReplacesThePassNameTable)
{
    // "holdout" is light by the table, IndexOB.X data; a near half (value 1) before a far one (value 2).
    OIIO::ImageBuf image = focus::test::makeImage(32, 16, {"R", "G", "B", "A", "Z", "holdout", "IndexOB.X"});
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x) {
            const bool near = x < 16;
            const float pixel[7] = {near ? 0.9f : 0.1f, 0.5f, 0.2f, 1.0f, near ? 1.0f : 8.0f, near ? 1.0f : 2.0f,
                                    near ? 1.0f : 2.0f};
            image.setpixel(x, y, pixel, 7);
        }
    focus::Lens lens;
    lens.focalLength_mm = 50, lens.fNumber = 1.4, lens.focusDistance_mm = 3000, lens.sensorWidth_mm = 36;
    // How many pixels of channel `name` hold a value the input never had (a blend of 1 and 2).
    auto blended = [&](const std::optional<std::vector<std::string>>& listed, const char* name) {
        focus::DefocusOptions options;
        options.data.listed = listed;
        OIIO::ImageBuf out;
        EXPECT_TRUE(focus::defocus(out, image, lens, options)) << out.geterror();
        const int c = out.spec().channelindex(name);
        int count = 0;
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 32; ++x)
                count += out.getchannel(x, y, 0, c) != 1.0f && out.getchannel(x, y, 0, c) != 2.0f;
        return count;
    };
    EXPECT_GT(blended(std::nullopt, "holdout"), 0);  // the table: holdout is light, blurred
    EXPECT_EQ(blended(std::nullopt, "IndexOB.X"), 0);
    const std::vector<std::string> holdout{"holdout"};
    EXPECT_EQ(blended(holdout, "holdout"), 0);  // the list: exactly its channels are data
    EXPECT_GT(blended(holdout, "IndexOB.X"), 0);
    EXPECT_GT(blended(std::vector<std::string>{}, "IndexOB.X"), 0);  // none: only depth is carried
    focus::DefocusOptions options;
    options.data.listed = std::vector<std::string>{"IndexMA.X"};
    OIIO::ImageBuf out;
    EXPECT_FALSE(focus::defocus(out, image, lens, options));
    EXPECT_NE(out.geterror().find("data channel \"IndexMA.X\" is not a channel of the image"), std::string::npos)
        << out.geterror();
}

TEST(Defocus, DataPassesKeepTheirValuesAcrossADepthEdge)
{
    // A near object (id 1, normal +x) before a far one (id 2, normal +y), split at x = 16: every method's output
    // holds only the ids and normals the input has, never a blend.
    OIIO::ImageBuf image = focus::test::makeImage(32, 16, {"R", "G", "B", "A", "Z", "IndexOB.X", "Normal.X", "Normal.Y"});
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x) {
            const bool near = x < 16;
            const float pixel[8] = {near ? 0.9f : 0.1f, 0.5f, 0.2f, 1.0f, near ? 1.0f : 8.0f, near ? 1.0f : 2.0f,
                                    near ? 1.0f : 0.0f, near ? 0.0f : 1.0f};
            image.setpixel(x, y, pixel, 8);
        }
    focus::Lens lens;
    lens.focalLength_mm = 50, lens.fNumber = 1.4, lens.focusDistance_mm = 3000, lens.sensorWidth_mm = 36;
    for (focus::DefocusMethod method :
         {focus::DefocusMethod::Fft, focus::DefocusMethod::Layered, focus::DefocusMethod::Potmesil}) {
        focus::DefocusOptions options;
        options.method = method;
        OIIO::ImageBuf out;
        ASSERT_TRUE(focus::defocus(out, image, lens, options)) << out.geterror();
        const int id = out.spec().channelindex("IndexOB.X"), nx = out.spec().channelindex("Normal.X");
        ASSERT_GE(id, 0);
        ASSERT_GE(nx, 0);
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 32; ++x) {
                const float v = out.getchannel(x, y, 0, id), n = out.getchannel(x, y, 0, nx);
                EXPECT_TRUE(v == 1.0f || v == 2.0f) << x << "," << y << ": id " << v;
                EXPECT_TRUE(n == 0.0f || n == 1.0f) << x << "," << y << ": normal " << n;
            }
    }
}

TEST(Defocus, ProgressRunsFromZeroToOneOnTheCallingThread)
{
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Disc);
    std::vector<float> reports;
    std::vector<std::thread::id> threads;
    options.progress = [&](float done) {
        reports.push_back(done);
        threads.push_back(std::this_thread::get_id());
    };
    OIIO::ImageBuf dst;
    ASSERT_TRUE(focus::defocus(dst, layeredScene(64, 96, 1), testLens(), options, {}, 4)) << dst.geterror();
    ASSERT_GE(reports.size(), 2u);
    EXPECT_EQ(reports.front(), 0.0f);
    EXPECT_EQ(reports.back(), 1.0f);
    EXPECT_TRUE(std::is_sorted(reports.begin(), reports.end()));
    for (std::thread::id id : threads)
        EXPECT_EQ(id, std::this_thread::get_id());
}

TEST(Defocus, StatsDescribeTheRun)
{
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Disc);
    focus::DefocusStats stats;
    options.stats = &stats;
    const OIIO::ImageBuf src = layeredScene(60, 44, 1);
    defocused(src, options);
    EXPECT_GT(stats.bankLevels, 1);
    EXPECT_NEAR(stats.maxCocDiameter_px, 9.0, 1e-3);
    EXPECT_LE(stats.maxNeighbourDifference, options.bank.maxNeighbourDifference);
    EXPECT_EQ(stats.samples, 60 * 44);
    EXPECT_GT(stats.bankBytes, 0u);
}

}  // namespace

namespace {

// The library, not only the command line, keeps NaN/Inf colour from spreading and draws round bokeh on
// non-square pixels.
TEST(Defocus, TheLibraryContainsNonFiniteColour)
{
    OIIO::ImageBuf image = focus::test::makeImage(32, 32, {"R", "G", "B", "A", "Z"});
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const float pixel[5] = {0.5f, 0.5f, 0.5f, 1.0f, 4.0f};
            image.setpixel(x, y, pixel, 5);
        }
    const float bad[5] = {std::numeric_limits<float>::quiet_NaN(), 0.5f, 0.5f, 1.0f, 4.0f};
    image.setpixel(16, 16, bad, 5);
    focus::Lens lens;
    lens.focalLength_mm = 50, lens.fNumber = 1.4, lens.focusDistance_mm = 1000, lens.sensorWidth_mm = 36;
    for (focus::NonFinitePolicy policy : {focus::NonFinitePolicy::Drop, focus::NonFinitePolicy::Clamp})
        for (focus::DefocusMethod method : {focus::DefocusMethod::Fft, focus::DefocusMethod::Potmesil}) {
            focus::DefocusOptions options;
            options.method = method;
            options.nonFinite = policy;
            focus::DefocusStats stats;
            options.stats = &stats;
            OIIO::ImageBuf out;
            ASSERT_TRUE(focus::defocus(out, image, lens, options)) << out.geterror();
            const auto pixelStats = OIIO::ImageBufAlgo::computePixelStats(out);
            for (int c = 0; c < 4; ++c)  // R, G, B, A (a dropped sample's Z is passed through as NaN)
                EXPECT_EQ(pixelStats.nancount[size_t(c)] + pixelStats.infcount[size_t(c)], 0u) << "channel " << c;
            EXPECT_EQ(stats.nonFiniteSamples, 1);
        }
}

TEST(Defocus, TheLibraryTakesThePixelAspectFromTheHeader)
{
    OIIO::ImageBuf square = makeScene(24, 16, randomColours(5), constantDepth(0.6));
    OIIO::ImageBuf anamorphic = square;
    anamorphic.specmod().attribute("PixelAspectRatio", 2.0f);
    focus::Lens lens;  // a CoC of about 7 px
    lens.focalLength_mm = 50, lens.fNumber = 1, lens.focusDistance_mm = 200, lens.sensorWidth_mm = 36;
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Disc);
    OIIO::ImageBuf fromHeader, byHand;
    ASSERT_TRUE(focus::defocus(fromHeader, anamorphic, lens, options)) << fromHeader.geterror();
    options.psf.aspect = 0.5;
    ASSERT_TRUE(focus::defocus(byHand, square, lens, options)) << byHand.geterror();
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(fromHeader, byHand, 0.0f, 0.0f).maxerror, 0.0);
    OIIO::ImageBuf round;
    options.psf.aspect = 1.0;
    ASSERT_TRUE(focus::defocus(round, square, lens, options)) << round.geterror();
    EXPECT_GT(OIIO::ImageBufAlgo::compare(fromHeader, round, 0.0f, 0.0f).maxerror, 1e-3);
}

}  // namespace

namespace {

TEST(Defocus, TheOutputsHeaderHoldsTheLensThatMadeIt)
{
    focus::Lens lens;
    lens.focalLength_mm = 85, lens.fNumber = 2.8, lens.focusDistance_mm = 3500, lens.sensorWidth_mm = 24.9;
    lens.sceneUnits = focus::LengthUnit::Centimetre, lens.cocModel = focus::CocModel::Potmesil;
    focus::DefocusOptions options = optionsFor(focus::PsfKind::Blades);
    OIIO::ImageBuf out;
    ASSERT_TRUE(focus::defocus(out, makeScene(16, 12, randomColours(3), constantDepth(300.0)), lens, options))
        << out.geterror();
    EXPECT_FLOAT_EQ(out.spec().get_float_attribute("focalLength"), 85.0f);
    EXPECT_FLOAT_EQ(out.spec().get_float_attribute("FNumber"), 2.8f);
    EXPECT_FLOAT_EQ(out.spec().get_float_attribute("focus"), 3.5f);  // OpenEXR's focus is in metres
    EXPECT_EQ(out.spec().get_string_attribute("focus:psf"), "blades");
    EXPECT_EQ(out.spec().get_string_attribute("focus:method"), "potmesil");
    focus::Lens back;
    std::string why;
    ASSERT_TRUE(focus::lensFromHeader(out.spec(), back, &why)) << why;
    EXPECT_NEAR(back.focalLength_mm, 85.0, 1e-4);
    EXPECT_NEAR(back.fNumber, 2.8, 1e-6);
    EXPECT_NEAR(back.focusDistance_mm, 3500.0, 1e-3);
    EXPECT_NEAR(back.sensorWidth_mm, 24.9, 1e-5);
    EXPECT_EQ(back.sceneUnits, focus::LengthUnit::Centimetre);
    EXPECT_EQ(back.cocModel, focus::CocModel::Potmesil);
}

}  // namespace

namespace {

TEST(Defocus, APortraitFrameWithAutoFitHasItsFilmBackAlongTheHeight)
{
    const OIIO::ImageBuf portrait = makeScene(12, 20, randomColours(8), constantDepth(0.5));
    focus::Lens fit;
    fit.focalLength_mm = 50, fit.fNumber = 1.4, fit.focusDistance_mm = 2000, fit.sensorWidth_mm = 36;
    fit.sensorFit = focus::SensorFit::Auto;
    focus::Lens byHand = fit;
    byHand.sensorFit = focus::SensorFit::Horizontal;
    byHand.sensorWidth_mm = 36.0 * 12 / 20;
    OIIO::ImageBuf a, b, wrong;
    ASSERT_TRUE(focus::defocus(a, portrait, fit, optionsFor(focus::PsfKind::Disc))) << a.geterror();
    ASSERT_TRUE(focus::defocus(b, portrait, byHand, optionsFor(focus::PsfKind::Disc))) << b.geterror();
    fit.sensorFit = focus::SensorFit::Horizontal;
    ASSERT_TRUE(focus::defocus(wrong, portrait, fit, optionsFor(focus::PsfKind::Disc))) << wrong.geterror();
    const auto pixels = [](const OIIO::ImageBuf& x) { return OIIO::ImageBufAlgo::channels(x, 4, {0, 1, 2, 3}); };
    EXPECT_EQ(OIIO::ImageBufAlgo::compare(pixels(a), pixels(b), 0.0f, 0.0f).maxerror, 0.0);
    EXPECT_GT(OIIO::ImageBufAlgo::compare(pixels(a), pixels(wrong), 0.0f, 0.0f).maxerror, 1e-3);
}

}  // namespace
