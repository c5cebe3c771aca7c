// Tests of src/psf*.cpp, src/psf/pixel_integration.cpp and src/psf/radial_profile.cpp: the PSF kinds and
// their pixel integration (eq. 23).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "psf/pixel_integration.h"
#include "focus/lommel.h"
#include "focus/psf.h"
#include "test_support.h"

namespace focus {
namespace {

constexpr double kPi = 3.14159265358979323846;

Lens testLens()
{
    Lens lens;
    lens.focalLength_mm = 50.0;
    lens.fNumber = 2.8;
    lens.sensorWidth_mm = 36.0;
    return lens;
}

std::unique_ptr<Psf> make(const PsfParams& params, const Lens& lens = testLens(), int width = 1920)
{
    std::string error;
    std::unique_ptr<Psf> psf = makePsf(params, lens, width, &error);
    EXPECT_TRUE(psf) << error;
    return psf;
}

std::unique_ptr<Psf> make(PsfKind kind, double aspect = 1.0)
{
    PsfParams params;
    params.kind = kind;
    params.aspect = aspect;
    return make(params);
}

PsfTable tableOf(const Psf& psf, double cocRadius_px, double offsetX_px = 0.0, double offsetY_px = 0.0)
{
    PsfTable table;
    psf.integrateOverPixels(cocRadius_px, offsetX_px, offsetY_px, table);
    return table;
}

double sumOf(const PsfTable& table) { return std::accumulate(table.weights.begin(), table.weights.end(), 0.0); }

double peakOf(const PsfTable& table) { return *std::max_element(table.weights.begin(), table.weights.end()); }

/// A lens whose Lommel scale is vPerPixel for a 1000 px image at 550 nm.
Lens lensWithVPerPixel(double vPerPixel)
{
    Lens lens = testLens();
    lens.fNumber = kPi * (lens.sensorWidth_mm / 1000.0) / (550e-6 * vPerPixel);
    return lens;
}

/// Reference: the area of the x-stretched disc (x/aspect)² + y² ≤ R² inside `rect`, by the midpoint rule on
/// its vertical chords.
double stretchedDiscAreaByChords(double R, double aspect, const detail::Rect& rect)
{
    const int steps = 20000;
    const double dx = (rect.x1 - rect.x0) / steps;
    double area = 0.0;
    for (int i = 0; i < steps; ++i) {
        const double x = rect.x0 + (i + 0.5) * dx;
        const double h = std::sqrt(std::max(0.0, R * R - (x / aspect) * (x / aspect)));
        area += std::max(0.0, std::min(rect.y1, h) - std::max(rect.y0, -h)) * dx;
    }
    return area;
}

/// Reference: composite Simpson with n × n intervals over `rect`.
double simpson2d(const std::function<double(double, double)>& f, const detail::Rect& rect, int n)
{
    const double hx = (rect.x1 - rect.x0) / n, hy = (rect.y1 - rect.y0) / n;
    const auto w = [n](int i) { return i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0); };
    double sum = 0.0;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
            sum += w(i) * w(j) * f(rect.x0 + i * hx, rect.y0 + j * hy);
    return sum * hx * hy / 9.0;
}

/// Reference: midpoint supersampling with n × n points over `rect`, for indicator kernels.
double supersample(const std::function<double(double, double)>& f, const detail::Rect& rect, int n)
{
    const double hx = (rect.x1 - rect.x0) / n, hy = (rect.y1 - rect.y0) / n;
    double sum = 0.0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
            sum += f(rect.x0 + (i + 0.5) * hx, rect.y0 + (j + 0.5) * hy);
    return sum * hx * hy;
}

/// Largest |table − reference(pixel)| over the pixels `include` accepts.
double worstPixelError(
    const PsfTable& table, double offsetX, double offsetY, const std::function<double(const detail::Rect&)>& reference,
    const std::function<bool(const detail::Rect&)>& include = [](const detail::Rect&) { return true; })
{
    double worst = 0.0;
    for (int dy = -table.radius; dy <= table.radius; ++dy)
        for (int dx = -table.radius; dx <= table.radius; ++dx) {
            const detail::Rect pixel = detail::pixelRect(dx, dy, offsetX, offsetY);
            if (include(pixel))
                worst = std::max(worst, std::abs(table.at(dx, dy) - reference(pixel)));
        }
    return worst;
}

/// Σ|a − b| and max |a − b| between tables normalised to sum 1 (eq. 24), aligned at their centres.
struct TableDifference {
    double l1, max;
};

TableDifference normalisedDifference(const PsfTable& a, const PsfTable& b)
{
    const double sumA = sumOf(a), sumB = sumOf(b);
    const auto weight = [](const PsfTable& t, int dx, int dy) {
        return std::abs(dx) <= t.radius && std::abs(dy) <= t.radius ? double(t.at(dx, dy)) : 0.0;
    };
    const int r = std::max(a.radius, b.radius);
    TableDifference difference{0.0, 0.0};
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
            const double d = std::abs(weight(a, dx, dy) / sumA - weight(b, dx, dy) / sumB);
            difference.l1 += d;
            difference.max = std::max(difference.max, d);
        }
    return difference;
}

std::string writeKernel(const std::string& name, int width, int height,
                        const std::function<float(int col, int row)>& value)
{
    OIIO::ImageBuf buf = test::makeImage(width, height, {"Y"});
    for (int row = 0; row < height; ++row)
        for (int col = 0; col < width; ++col) {
            const float v = value(col, row);
            buf.setpixel(col, row, &v, 1);
        }
    const std::string path = test::scratchDir() + "/" + name + ".exr";
    test::writeExr(buf, path);
    return path;
}

std::unique_ptr<Psf> makeImagePsf(const std::string& path, double rotation_deg = 0.0, double aspect = 1.0)
{
    PsfParams params;
    params.kind = PsfKind::Image;
    params.imagePath = path;
    params.rotation_deg = rotation_deg;
    params.aspect = aspect;
    return make(params);
}

std::unique_ptr<Psf> makeBlades(int blades, double rotation_deg, double roundness, double aspect = 1.0)
{
    PsfParams params;
    params.kind = PsfKind::Blades;
    params.blades = blades;
    params.rotation_deg = rotation_deg;
    params.roundness = roundness;
    params.aspect = aspect;
    return make(params);
}

TEST(PsfKind, NamesRoundTrip)
{
    for (PsfKind kind : {PsfKind::Lommel, PsfKind::Airy, PsfKind::Disc, PsfKind::Gaussian, PsfKind::Blades,
                         PsfKind::Image}) {
        const std::optional<PsfKind> parsed = parsePsfKind(psfKindName(kind));
        ASSERT_TRUE(parsed) << psfKindName(kind);
        EXPECT_EQ(*parsed, kind);
    }
    EXPECT_FALSE(parsePsfKind("bokeh"));
    EXPECT_FALSE(parsePsfKind(""));
}

TEST(PsfFactory, RejectsUnusableParameters)
{
    const std::string zeros = writeKernel("zeros", 4, 4, [](int, int) { return 0.0f; });
    const std::string missing = test::scratchDir() + "/no_such_kernel.exr";
    struct Case {
        std::function<void(PsfParams&)> edit;
        std::string mentions;
    };
    const std::vector<Case> cases = {
        {[](PsfParams& p) { p.kind = PsfKind::Blades; p.blades = 2; }, "blades"},
        {[](PsfParams& p) { p.kind = PsfKind::Blades; p.roundness = -0.1; }, "roundness"},
        {[](PsfParams& p) { p.kind = PsfKind::Blades; p.roundness = 1.5; }, "roundness"},
        {[](PsfParams& p) { p.kind = PsfKind::Disc; p.aspect = 0.0; }, "aspect"},
        {[](PsfParams& p) { p.kind = PsfKind::Gaussian; p.aspect = -1.0; }, "aspect"},
        {[](PsfParams& p) { p.kind = PsfKind::Airy; p.aspect = NAN; }, "aspect"},
        {[](PsfParams& p) { p.kind = PsfKind::Lommel; p.wavelength_nm = 0.0; }, "wavelength"},
        {[](PsfParams& p) { p.kind = PsfKind::Image; }, "image"},
        {[&](PsfParams& p) { p.kind = PsfKind::Image; p.imagePath = missing; }, missing},
        {[&](PsfParams& p) { p.kind = PsfKind::Image; p.imagePath = zeros; }, zeros},
    };
    for (const Case& c : cases) {
        PsfParams params;
        c.edit(params);
        std::string error;
        EXPECT_EQ(makePsf(params, testLens(), 1920, &error), nullptr) << c.mentions;
        EXPECT_NE(error.find(c.mentions), std::string::npos) << error;
        EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    }
}

TEST(PsfLommel, ScaleIsEquationSeventeenForOnePixel)
{
    // v = k (d / 2F) r'' with k = 2π/λ, d = F/n the aperture and r'' one pixel pitch.
    const Lens lens = testLens();
    const double k = 2.0 * kPi / 550e-6;
    const double expected =
        k * lens.apertureDiameter_mm() / (2.0 * lens.focalLength_mm) * (lens.sensorWidth_mm / 1920.0);
    EXPECT_NEAR(lommelVPerPixel(lens, 1920, 550.0), expected, 1e-12 * expected);
}

TEST(PsfLommel, GeometricEdgeLiesOnTheCircleOfConfusion)
{
    PsfParams params;
    params.kind = PsfKind::Lommel;
    const std::unique_ptr<Psf> psf = make(params);
    const double R = 20.0;
    const auto meanIntensity = [&](double r0, double r1) {
        double sum = 0.0;
        for (int i = 0; i < 1000; ++i)
            sum += psf->intensity(r0 + (r1 - r0) * (i + 0.5) / 1000.0, 0.0, R);
        return sum / 1000.0;
    };
    EXPECT_GT(meanIntensity(0.7 * R, 0.8 * R), 100.0 * meanIntensity(1.1 * R, 1.2 * R));
    // The lit disc is flat on average at (2/u)² · I0, u = κR, with rings about it.
    const double u = lommelVPerPixel(testLens(), 1920, 550.0) * R;
    EXPECT_NEAR(meanIntensity(0.2 * R, 0.8 * R), 4.0 / (u * u), 0.2 * 4.0 / (u * u));
}

TEST(PsfLommel, InFocusIsTheLensAiryDisc)
{
    // At f/5.6 on a 36 mm, 1920 px film the Airy disc's first dark ring is 0.2 px out: most of the light
    // stays in the sample's pixel, but not all of it, and none is lost to the table's edge beyond eq. 24.
    PsfParams params;
    params.kind = PsfKind::Lommel;
    Lens lens = testLens();
    lens.fNumber = 5.6;
    const std::unique_ptr<Psf> psf = make(params, lens);
    const PsfTable table = tableOf(*psf, 0.0);
    EXPECT_GE(table.radius, 1);
    const double share = table.at(0, 0) / sumOf(table);
    EXPECT_GT(share, 0.9);
    EXPECT_LT(share, 0.999);
    EXPECT_FLOAT_EQ(table.at(1, 0), table.at(0, 1));
}

TEST(PsfLommel, PixelIntegralsMatchSimpsonQuadrature)
{
    // κ = 5 v/px and R = 3 px: u = 15, the rings a pixel or so wide.
    PsfParams params;
    params.kind = PsfKind::Lommel;
    params.aspect = 1.25;
    const std::unique_ptr<Psf> psf = make(params, lensWithVPerPixel(5.0), 1000);
    const double R = 3.0, ox = 0.15, oy = -0.3;
    const PsfTable table = tableOf(*psf, R, ox, oy);
    const double support = psf->supportRadius_px(R);
    const auto f = [&](double x, double y) { return psf->intensity(x, y, R); };
    // Inside the support the pattern is smooth; at the support it is cut, which Simpson would not resolve.
    const double worst = worstPixelError(
        table, ox, oy, [&](const detail::Rect& p) { return simpson2d(f, p, 24); },
        [&](const detail::Rect& p) { return detail::farthestDistance(detail::unstretched(p, 1.25)) < support / 1.25; });
    std::cout << "[ measured ] lommel u=15 table vs Simpson: max pixel error / peak = " << worst / peakOf(table)
              << "\n";
    EXPECT_LT(worst, 1e-4 * peakOf(table));
}

TEST(PsfLommel, LargeDefocusTableHoldsThePupilEnergy)
{
    // f/2.8, 36 mm, 1920 px: κ ≈ 38 v/px, so R = 64 px is u ≈ 2450 with ~200 rings. ∫ I dA = 4π in v units
    // for every u (the energy through the pupil): the table, in px², holds 4π/κ² less the skirt beyond its
    // support (< 2.5 %, measured in lommel_test).
    PsfParams params;
    params.kind = PsfKind::Lommel;
    const std::unique_ptr<Psf> psf = make(params);
    const double kappa = lommelVPerPixel(testLens(), 1920, 550.0);
    const auto start = std::chrono::steady_clock::now();
    const PsfTable table = tableOf(*psf, 64.0);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "[ measured ] lommel R=64 px at f/2.8 (u=" << kappa * 64.0 << "): table " << table.width() << "x"
              << table.width() << " built in " << seconds << " s\n";
    const double share = sumOf(table) * kappa * kappa / (4.0 * kPi);
    std::cout << "[ measured ] its energy share of 4pi/kappa^2: " << share << "\n";
    EXPECT_GT(share, 0.975);
    EXPECT_LT(share, 1.0);
    EXPECT_EQ(table.radius, int(std::ceil(64.0 + 8.0 * kPi / kappa - 0.5)));
    // Across the lit disc the pixels average the rings to the mean level (2/u)²: no ring aliasing.
    const double u = kappa * 64.0, mean = 4.0 / (u * u);
    for (int d : {0, 10, 25, 40})
        EXPECT_NEAR(table.at(d, 0), mean, 0.15 * mean) << "dx = " << d;
}

TEST(PsfLommel, EdgePixelsOfALargeDefocusMatchSimpson)
{
    // Near the geometric edge the rings are 2π/κ ≈ 0.16 px apart: the shells must integrate them.
    PsfParams params;
    params.kind = PsfKind::Lommel;
    const std::unique_ptr<Psf> psf = make(params);
    const double R = 16.0;
    const PsfTable table = tableOf(*psf, R, 0.2, 0.1);
    const auto f = [&](double x, double y) { return psf->intensity(x, y, R); };
    double worst = 0.0;
    for (int dx : {13, 14, 15, 16}) {
        const double reference = simpson2d(f, detail::pixelRect(dx, 3, 0.2, 0.1), 160);
        worst = std::max(worst, std::abs(table.at(dx, 3) - reference) / reference);
    }
    std::cout << "[ measured ] lommel R=16 px edge pixels vs Simpson: max relative error " << worst << "\n";
    EXPECT_LT(worst, 2e-3);
}

/// The Lommel table as the series integrated it before the march: I(u, v) at two Gauss points (Simpson's order)
/// in every shell 0.25 wide in v, 25 shells per ring where the rings are finest, for a 1000 px image at κ v/px.
PsfTable fineShellLommelTable(double kappa, double R, double offsetX, double offsetY)
{
    const double support = R + 8.0 * kPi / kappa, shell = 0.25 / kappa;
    const detail::GaussLegendre rule(2);
    const detail::RadialProfile shells = detail::profileFromPoints(
        [&](double r) { return lommel::intensity(kappa * R, kappa * r); }, rule, {support, shell, shell});
    PsfTable table;
    detail::fillTable(support, offsetX, offsetY, detail::TableSymmetry::None,
                      [&](const detail::Rect& p) { return detail::integrateProfileOverRect(shells, p); }, table);
    return table;
}

TEST(PixelIntegration, SymmetricFillsEqualTheFullOne)
{
    // A round profile on square pixels: evaluating an eighth (Octant) or a quarter (Quadrant) of the table and
    // mirroring it must give every pixel the full evaluation's weight, at a centred and a diagonal offset.
    const detail::GaussLegendre rule(2);
    const detail::RadialProfile shells = detail::profileFromPoints(
        [](double r) { return 1.0 + std::cos(3.0 * r); }, rule, {6.3, 1.0 / 32.0, 1.0 / 32.0});
    const auto weight = [&](const detail::Rect& p) { return detail::integrateProfileOverRect(shells, p); };
    for (const double offset : {0.0, 0.25}) {
        PsfTable full, octant, quadrant;
        detail::fillTable(6.3, offset, offset, detail::TableSymmetry::None, weight, full);
        detail::fillTable(6.3, offset, offset, detail::TableSymmetry::Octant, weight, octant);
        detail::fillTable(6.3, offset, offset, detail::TableSymmetry::Quadrant, weight, quadrant);
        ASSERT_EQ(octant.radius, full.radius);
        ASSERT_EQ(quadrant.radius, full.radius);
        for (int dy = -full.radius; dy <= full.radius; ++dy)
            for (int dx = -full.radius; dx <= full.radius; ++dx) {
                EXPECT_NEAR(octant.at(dx, dy), full.at(dx, dy), 1e-6f * std::max(1.0f, full.at(dx, dy)))
                    << offset << ": " << dx << "," << dy;
                EXPECT_NEAR(quadrant.at(dx, dy), full.at(dx, dy), 1e-6f * std::max(1.0f, full.at(dx, dy)))
                    << offset << ": " << dx << "," << dy;
            }
    }
}

TEST(PsfLommel, TablesMatchTheFineShellSeriesIntegration)
{
    // κ = 306 v/px is f/1.4 on a 36 mm sensor 480 px wide (rings ~0.02 px apart at the edge), 25.7 f/8 at
    // 1000 px and 3.2 f/16 at 4000 px; the radii run from the lens's own Airy disc to ~1500 rings, through the
    // series (u < 25) and the march.
    struct Case {
        double kappa, R, offsetX, offsetY;
    };
    const Case cases[] = {{306.0, 0.0, 0.25, -0.125}, {306.0, 0.05, 0.25, -0.125}, {306.0, 0.3, 0.25, -0.125},
                          {306.0, 1.0, 0.25, -0.125}, {306.0, 5.0, 0.0, 0.0},       {25.7, 0.0, -0.2, 0.45},
                          {25.7, 0.5, -0.2, 0.45},    {25.7, 3.0, -0.2, 0.45},      {25.7, 12.0, 0.0, 0.0},
                          {3.2, 0.0, 0.3, 0.1},       {3.2, 3.0, 0.3, 0.1},         {3.2, 12.0, 0.3, 0.1}};
    PsfParams params;
    params.kind = PsfKind::Lommel;
    TableDifference worst{0.0, 0.0};
    for (const Case& c : cases) {
        const std::unique_ptr<Psf> psf = make(params, lensWithVPerPixel(c.kappa), 1000);
        const PsfTable table = tableOf(*psf, c.R, c.offsetX, c.offsetY);
        const PsfTable reference = fineShellLommelTable(c.kappa, c.R, c.offsetX, c.offsetY);
        ASSERT_EQ(table.radius, reference.radius) << c.kappa << ", " << c.R;
        const TableDifference d = normalisedDifference(table, reference);
        EXPECT_LT(d.max, 1e-4) << "kappa " << c.kappa << ", R " << c.R;
        worst = {std::max(worst.l1, d.l1), std::max(worst.max, d.max)};
    }
    std::cout << "[ measured ] lommel tables vs fine-shell series integration: max |difference| " << worst.max
              << ", max L1 " << worst.l1 << "\n";
    EXPECT_LT(worst.l1, 5e-4);  // the bank's neighbour bound is 0.02
}

TEST(PsfLommel, InterleavedRadiiGetTheTablesOfAFreshPsf)
{
    // Each radius's profile is kept for the sub-pixel phases that follow it; radii asked for in between must not
    // change what a radius gets.
    PsfParams params;
    params.kind = PsfKind::Lommel;
    const std::unique_ptr<Psf> psf = make(params);
    const double radii[] = {3.0, 7.5, 3.0, 0.2, 7.5, 3.0};
    for (size_t i = 0; i < std::size(radii); ++i) {
        const double offset = 0.1 * double(i) - 0.25;
        EXPECT_EQ(tableOf(*psf, radii[i], offset, 0.1).weights, tableOf(*make(params), radii[i], offset, 0.1).weights)
            << "call " << i;
    }
}

TEST(PsfGeometric, ZeroCocPutsAllWeightInTheSamplePixel)
{
    const std::string kernel = writeKernel("dot", 3, 3, [](int c, int r) { return c == 1 && r == 1 ? 1.0f : 0.0f; });
    std::vector<std::unique_ptr<Psf>> kinds;
    kinds.push_back(make(PsfKind::Disc, 1.5));
    kinds.push_back(make(PsfKind::Gaussian));
    kinds.push_back(make(PsfKind::Airy, 0.7));
    kinds.push_back(makeBlades(5, 10.0, 0.2));
    kinds.push_back(makeImagePsf(kernel));
    for (const auto& psf : kinds)
        for (double R : {0.0, 5e-7})
            for (auto [ox, oy] : {std::pair{0.0, 0.0}, {0.3, -0.2}, {0.5, 0.5}, {-0.5, 0.25}}) {
                const PsfTable table = tableOf(*psf, R, ox, oy);
                EXPECT_EQ(table.at(0, 0), 1.0f);
                EXPECT_EQ(sumOf(table), 1.0);
                EXPECT_EQ(psf->intensity(0.0, 0.0, R), 1.0);
                EXPECT_EQ(psf->intensity(0.1, 0.0, R), 0.0);
            }
}

TEST(PsfDisc, WeightsAreExactCircleAreas)
{
    for (double aspect : {1.0, 1.6, 0.55}) {
        const std::unique_ptr<Psf> psf = make(PsfKind::Disc, aspect);
        const double R = 3.7, ox = 0.21, oy = -0.33;
        const PsfTable table = tableOf(*psf, R, ox, oy);
        EXPECT_NEAR(sumOf(table), kPi * R * R * aspect, 1e-5);  // float weights
        const double worst = worstPixelError(table, ox, oy, [&](const detail::Rect& p) {
            return stretchedDiscAreaByChords(R, aspect, p);
        });
        EXPECT_LT(worst, 1e-6) << "aspect " << aspect;
        // The x-stretch: the kernel reaches aspect·R along x and R along y.
        EXPECT_EQ(psf->intensity(0.95 * aspect * R, 0.0, R), 1.0);
        EXPECT_EQ(psf->intensity(1.05 * aspect * R, 0.0, R), 0.0);
        EXPECT_EQ(psf->intensity(0.0, 0.95 * R, R), 1.0);
        EXPECT_EQ(psf->intensity(0.0, 1.05 * R, R), 0.0);
    }
    // A disc well inside its pixel stays there.
    const PsfTable small = tableOf(*make(PsfKind::Disc), 0.3);
    EXPECT_NEAR(small.at(0, 0), kPi * 0.09, 1e-7);
    EXPECT_NEAR(sumOf(small), small.at(0, 0), 1e-12);
}

TEST(PsfGaussian, InteriorPixelsMatchTheErfProduct)
{
    const std::unique_ptr<Psf> psf = make(PsfKind::Gaussian);
    const double R = 6.0, sigma = R / 2.0, ox = 0.2, oy = 0.35;
    const PsfTable table = tableOf(*psf, R, ox, oy);
    EXPECT_DOUBLE_EQ(psf->supportRadius_px(R), 3.0 * sigma);
    const auto exact = [&](const detail::Rect& p) {
        const double s = sigma * std::sqrt(2.0);
        return 0.5 * kPi * sigma * sigma * (std::erf(p.x1 / s) - std::erf(p.x0 / s))
               * (std::erf(p.y1 / s) - std::erf(p.y0 / s));
    };
    const double worst = worstPixelError(
        table, ox, oy, exact, [&](const detail::Rect& p) { return detail::farthestDistance(p) < 3.0 * sigma; });
    std::cout << "[ measured ] gaussian interior pixels vs erf product: max error / peak = " << worst / peakOf(table)
              << "\n";
    EXPECT_LT(worst, 2e-5 * peakOf(table));
}

TEST(PsfAiry, FirstDarkRingLiesOnTheCircleOfConfusion)
{
    const std::unique_ptr<Psf> psf = make(PsfKind::Airy);
    const double R = 2.5;
    EXPECT_LT(psf->intensity(R, 0.0, R), 1e-20);
    EXPECT_EQ(psf->intensity(0.0, 0.0, R), 1.0);
    EXPECT_NEAR(psf->supportRadius_px(R), R * 10.173468135062722 / 3.8317059702075125, 1e-12);
    const PsfTable table = tableOf(*psf, R, 0.1, 0.4);
    const auto f = [&](double x, double y) { return psf->intensity(x, y, R); };
    // Cut at a dark ring, the pattern is smooth everywhere: every pixel can be compared.
    const double worst = worstPixelError(table, 0.1, 0.4, [&](const detail::Rect& p) { return simpson2d(f, p, 32); });
    std::cout << "[ measured ] airy table vs Simpson: max pixel error / peak = " << worst / peakOf(table) << "\n";
    EXPECT_LT(worst, 1e-5 * peakOf(table));
}

TEST(PsfSymmetry, MirroredQuadrantEqualsTheFullTable)
{
    std::vector<std::unique_ptr<Psf>> kinds;
    kinds.push_back(make(PsfKind::Disc, 1.3));
    kinds.push_back(make(PsfKind::Gaussian, 0.8));
    kinds.push_back(make(PsfKind::Airy));
    kinds.push_back(make(PsfKind::Lommel, 1.2));
    kinds.push_back(makeBlades(6, 0.0, 0.4, 1.1));
    for (const auto& psf : kinds) {
        ASSERT_TRUE(psf->hasQuadrantSymmetry());
        // An offset of 1e-12 px takes the unmirrored path and gives the same table up to rounding.
        const PsfTable mirrored = tableOf(*psf, 4.3), full = tableOf(*psf, 4.3, 1e-12, 0.0);
        ASSERT_EQ(mirrored.radius, full.radius);
        for (size_t i = 0; i < full.weights.size(); ++i)
            ASSERT_NEAR(mirrored.weights[i], full.weights[i], 1e-6 * peakOf(full)) << i;
    }
}

TEST(PsfSymmetry, FlagsFollowTheShape)
{
    EXPECT_TRUE(makeBlades(6, 0.0, 0.0)->hasQuadrantSymmetry());
    EXPECT_TRUE(makeBlades(4, 45.0, 0.0)->hasQuadrantSymmetry());
    EXPECT_FALSE(makeBlades(6, 10.0, 0.0)->hasQuadrantSymmetry());
    EXPECT_TRUE(makeBlades(6, 10.0, 0.0)->hasPointSymmetry());
    EXPECT_FALSE(makeBlades(5, 0.0, 0.0)->hasQuadrantSymmetry());
    EXPECT_FALSE(makeBlades(5, 0.0, 0.0)->hasPointSymmetry());
    EXPECT_TRUE(makeBlades(5, 0.0, 1.0)->hasQuadrantSymmetry());  // fully round: a disc
    for (PsfKind kind : {PsfKind::Lommel, PsfKind::Airy, PsfKind::Disc, PsfKind::Gaussian}) {
        EXPECT_TRUE(make(kind, 1.7)->hasQuadrantSymmetry());
        EXPECT_TRUE(make(kind, 1.7)->hasPointSymmetry());
    }
    // The symmetry claims hold for the intensities themselves.
    const std::unique_ptr<Psf> hexagon = makeBlades(6, 10.0, 0.0);
    const std::unique_ptr<Psf> pentagon = makeBlades(5, 0.0, 0.0);
    EXPECT_EQ(hexagon->intensity(-3.0, -2.5, 4.0), hexagon->intensity(3.0, 2.5, 4.0));
    EXPECT_NE(pentagon->intensity(-3.6, 0.0, 4.0), pentagon->intensity(3.6, 0.0, 4.0));
}

TEST(PsfBlades, RotationTurnsTheIrisCounterClockwise)
{
    const double R = 10.0;
    const std::unique_ptr<Psf> square = makeBlades(4, 0.0, 0.0);    // vertices on the axes
    const std::unique_ptr<Psf> turned = makeBlades(4, 45.0, 0.0);   // vertices on the diagonals
    EXPECT_EQ(square->intensity(9.0, 0.0, R), 1.0);
    EXPECT_EQ(square->intensity(6.0, 6.0, R), 0.0);
    EXPECT_EQ(turned->intensity(9.0, 0.0, R), 0.0);
    EXPECT_EQ(turned->intensity(6.0, 6.0, R), 1.0);
    // A triangle with a vertex at 90°: counter-clockwise as seen, so at the top of the image (y down).
    const std::unique_ptr<Psf> triangle = makeBlades(3, 90.0, 0.0);
    EXPECT_EQ(triangle->intensity(0.0, -9.0, R), 1.0);
    EXPECT_EQ(triangle->intensity(0.0, 9.0, R), 0.0);
}

TEST(PsfBlades, StraightIrisWeightsArePolygonAreas)
{
    for (int blades : {3, 5, 6, 8}) {
        const std::unique_ptr<Psf> psf = makeBlades(blades, 17.0, 0.0);
        const double R = 5.5;
        const double polygon = 0.5 * blades * R * R * std::sin(2.0 * kPi / blades);
        EXPECT_NEAR(sumOf(tableOf(*psf, R, 0.3, -0.1)), polygon, 1e-5 * polygon) << blades;
    }
    const double R = 5.5;
    EXPECT_NEAR(sumOf(tableOf(*makeBlades(6, 0.0, 1.0), R)), kPi * R * R, 1e-4 * kPi * R * R);
    const double half = sumOf(tableOf(*makeBlades(6, 0.0, 0.5), R));
    EXPECT_GT(half, 0.5 * 6.0 * R * R * std::sin(kPi / 3.0));
    EXPECT_LT(half, kPi * R * R);
}

TEST(PsfBlades, WeightsMatchSupersampledIntensity)
{
    const double R = 4.0, ox = 0.2, oy = -0.1, aspect = 1.3;
    const std::unique_ptr<Psf> psf = makeBlades(5, 17.0, 0.3, aspect);
    const PsfTable table = tableOf(*psf, R, ox, oy);
    const auto f = [&](double x, double y) { return psf->intensity(x, y, R); };
    const double worst = worstPixelError(table, ox, oy, [&](const detail::Rect& p) { return supersample(f, p, 400); });
    std::cout << "[ measured ] blades table vs 400x400 supersampling: max pixel error " << worst << "\n";
    EXPECT_LT(worst, 3e-3);  // the supersampling's own error on the edges
    EXPECT_NEAR(table.at(0, 0), 1.0, 1e-6);
}

TEST(PsfImage, KernelSpansTheCocDiameter)
{
    // An 8 × 4 white kernel at R = 8 px is a 16 × 8 px rectangle: its edges cut the outer pixels in half.
    const std::unique_ptr<Psf> psf = makeImagePsf(writeKernel("flat", 8, 4, [](int, int) { return 1.0f; }));
    const PsfTable table = tableOf(*psf, 8.0);
    EXPECT_NEAR(sumOf(table), 16.0 * 8.0, 1e-4);
    EXPECT_NEAR(table.at(7, 0), 1.0, 1e-6);
    EXPECT_NEAR(table.at(8, 0), 0.5, 1e-6);
    EXPECT_NEAR(table.at(0, 4), 0.5, 1e-6);
    EXPECT_EQ(table.at(0, 5), 0.0f);
    EXPECT_FALSE(psf->hasQuadrantSymmetry());
    EXPECT_FALSE(psf->hasPointSymmetry());
    // aspect 2 doubles the x extent.
    const PsfTable wide =
        tableOf(*makeImagePsf(writeKernel("flat2", 8, 4, [](int, int) { return 1.0f; }), 0.0, 2.0), 8.0);
    EXPECT_NEAR(sumOf(wide), 2.0 * 16.0 * 8.0, 1e-3);
    EXPECT_NEAR(wide.at(15, 0), 1.0, 1e-6);
    EXPECT_NEAR(wide.at(16, 0), 0.5, 1e-6);
}

TEST(PsfImage, OrientationAndRotation)
{
    // Light only in the kernel's right column: it lands right of the sample; turned 90° counter-clockwise
    // as seen, it lands above it (y down).
    const std::string path = writeKernel("right", 9, 9, [](int c, int) { return c == 8 ? 1.0f : 0.0f; });
    const auto centroid = [](const PsfTable& t) {
        double sx = 0.0, sy = 0.0, s = 0.0;
        for (int dy = -t.radius; dy <= t.radius; ++dy)
            for (int dx = -t.radius; dx <= t.radius; ++dx) {
                sx += dx * t.at(dx, dy);
                sy += dy * t.at(dx, dy);
                s += t.at(dx, dy);
            }
        return std::pair{sx / s, sy / s};
    };
    const auto [x0, y0] = centroid(tableOf(*makeImagePsf(path), 9.0));
    EXPECT_GT(x0, 7.0);
    EXPECT_NEAR(y0, 0.0, 1e-6);
    const auto [x1, y1] = centroid(tableOf(*makeImagePsf(path, 90.0), 9.0));
    EXPECT_NEAR(x1, 0.0, 1e-6);
    EXPECT_LT(y1, -7.0);
}

TEST(PsfImage, EncodedKernelsAreDecodedToLight)
{
    // An 8-bit PNG holds sRGB code values: 128 is 21.6 % of the light of 255, not 50 %.
    OIIO::ImageBuf png(OIIO::ImageSpec(8, 1, 1, OIIO::TypeUInt8));
    for (int col = 0; col < 8; ++col) {
        const float code = col < 4 ? 128.0f / 255.0f : 1.0f;
        png.setpixel(col, 0, &code, 1);
    }
    const std::string path = test::scratchDir() + "/half.png";
    ASSERT_TRUE(png.write(path)) << png.geterror();
    // R = 8: kernel pixels are 2 px wide, so pixels dx = ±6 read only the left or only the right half.
    const PsfTable table = tableOf(*makeImagePsf(path), 8.0);
    const double decoded = std::pow((128.0 / 255.0 + 0.055) / 1.055, 2.4);
    EXPECT_NEAR(table.at(-6, 0) / table.at(6, 0), decoded, 1e-3);
}

TEST(PsfImage, ShrunkKernelIsPrefilteredNotAliased)
{
    // A 256 × 256 checkerboard of single pixels shrunk to R = 2 px averages to ½ in every pixel it covers;
    // point samples 1/8 px apart would all land on 8-pixel multiples of the board and read all 1 or all 0.
    const std::unique_ptr<Psf> psf =
        makeImagePsf(writeKernel("checker", 256, 256, [](int c, int r) { return (c + r) % 2 ? 1.0f : 0.0f; }));
    const PsfTable table = tableOf(*psf, 2.0);
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            EXPECT_NEAR(table.at(dx, dy), 0.5, 0.01) << dx << ", " << dy;
}

TEST(PsfImage, WeightsAreTheKernelPixelsLightInEachPixel)
{
    // Each kernel pixel is a uniformly lit rectangle: for a 5 × 3 kernel at R, 2R/5 · aspect wide and 2R/5 high,
    // so a table pixel holds Σ value × overlap in x × overlap in y.
    const auto value = [](int col, int row) { return float(1 + (col + 3 * row) % 4); };
    const double R = 3.3, aspect = 1.4, ox = 0.3, oy = -0.2, cell = 2.0 * R / 5.0;
    const std::unique_ptr<Psf> psf = makeImagePsf(writeKernel("ramp", 5, 3, value), 0.0, aspect);
    const PsfTable table = tableOf(*psf, R, ox, oy);
    const auto overlap = [](double a0, double a1, double b0, double b1) {
        return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
    };
    const double worst = worstPixelError(table, ox, oy, [&](const detail::Rect& p) {
        double light = 0.0;
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 5; ++col) {
                const double x0 = (col - 2.5) * cell * aspect, y0 = (row - 1.5) * cell;
                light += value(col, row) * overlap(p.x0, p.x1, x0, x0 + cell * aspect)
                         * overlap(p.y0, p.y1, y0, y0 + cell);
            }
        return light;
    });
    EXPECT_LT(worst, 1e-5);  // float weights
}

TEST(PsfImage, TablesVaryContinuouslyWithTheCocRadius)
{
    // The bank bisects between radii whose tables differ by more than ε: tables that jumped (sub-pixel samples
    // entering the kernel, a prefilter level switching) would drive it to its spacing floor and past ε.
    // A hard-edged disc of radius 30 in a 64 × 64 kernel: a bokeh whose edge crosses pixels as R grows.
    const std::string disc = writeKernel("disc", 64, 64, [](int col, int row) {
        return std::hypot(col + 0.5 - 32.0, row + 0.5 - 32.0) <= 30.0 ? 1.0f : 0.0f;
    });
    std::vector<std::unique_ptr<Psf>> kernels;
    kernels.push_back(makeImagePsf(disc));
    kernels.push_back(makeImagePsf(disc, 30.0, 1.3));
    const double delta = 1e-3;
    double worst = 0.0, worstR = 0.0;
    for (const auto& psf : kernels)
        for (auto [ox, oy] : {std::pair{0.0, 0.0}, {0.25, 0.25}, {-0.25, 0.25}})
            for (double R = 0.1; R <= 8.0; R += 0.0097) {
                const double d = normalisedDifference(tableOf(*psf, R, ox, oy), tableOf(*psf, R + delta, ox, oy)).l1;
                if (d > worst) {
                    worst = d;
                    worstR = R;
                }
            }
    std::cout << "[ measured ] image tables at R and R + 1e-3 px, R in [0.1, 8]: max L1 " << worst << " at R = "
              << worstR << "\n";
    EXPECT_LT(worst, 0.01);
}

}  // namespace
}  // namespace focus
