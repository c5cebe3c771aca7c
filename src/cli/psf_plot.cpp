#include "focus/cli/psf_plot.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>

#include "io/allocation.h"
#include "io/srgb.h"
#include "focus/image_io.h"
#include "focus/lommel.h"

namespace focus {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMarginLeft = 48, kMarginRight = 20, kMarginTop = 24, kMarginBottom = 44;
constexpr int kMinPlotSide = 16;
constexpr int kFontSize = 14;
constexpr double kIntensityTick = 0.2;
/// The ranges a plot is drawn for: a grid line and a label every π of v, a legend line and a curve per u, and
/// the cost of a plot's pixels and curves (width × curves Lommel intensities) kept to moments.
constexpr int kLargestPlotSide = 16384;
constexpr double kLargestVmax = 1000.0;
constexpr size_t kMostCurves = 32;

/// Colours are written in linear light, like every image on the stack: writing the plot to PNG encodes it to
/// sRGB again, so the palette below is given in sRGB and decoded once.
std::vector<float> linearFromSrgb(float r, float g, float b)
{
    return {detail::srgbToLinear(r), detail::srgbToLinear(g), detail::srgbToLinear(b)};
}

const std::vector<float> kWhite = {1.0f, 1.0f, 1.0f};
const std::vector<float> kAxis = {0.0f, 0.0f, 0.0f};
const std::vector<float> kGrid = linearFromSrgb(0.85f, 0.85f, 0.85f);

void drawAxes(OIIO::ImageBuf& dst, const LommelPlotLayout& layout)
{
    namespace IBA = OIIO::ImageBufAlgo;
    for (int k = 1; k * kPi <= layout.vmax; ++k) {
        const int x = layout.column(k * kPi);
        IBA::render_line(dst, x, layout.top, x, layout.bottom, kGrid);
        IBA::render_line(dst, x, layout.bottom, x, layout.bottom + 4, kAxis);
    }
    for (int k = 1; k * kIntensityTick <= 1.0 + 1e-9; ++k) {
        const int y = layout.row(k * kIntensityTick);
        IBA::render_line(dst, layout.left, y, layout.right, y, kGrid);
        IBA::render_line(dst, layout.left - 4, y, layout.left, y, kAxis);
    }
    IBA::render_line(dst, layout.left, layout.bottom, layout.right, layout.bottom, kAxis);
    IBA::render_line(dst, layout.left, layout.top, layout.left, layout.bottom, kAxis);
}

/// One segment per pixel column: the rings of I(u, v) are wider than a column for any vmax a plot can show.
void drawCurve(OIIO::ImageBuf& dst, const LommelPlotLayout& layout, double u, const std::vector<float>& colour)
{
    int lastX = layout.left, lastY = layout.row(lommel::intensity(u, 0.0));
    for (int x = layout.left + 1; x <= layout.right; ++x) {
        const double v = layout.vmax * (x - layout.left) / double(layout.right - layout.left);
        const int y = layout.row(lommel::intensity(u, v));
        // Each segment skips its first point, the last one's end, but for the first, which is v = 0.
        OIIO::ImageBufAlgo::render_line(dst, lastX, lastY, x, y, colour, x > layout.left + 1);
        lastX = x;
        lastY = y;
    }
}

/// A text anchored at (x, y), left out where the anchor lies outside the image: OIIO 2.4 aborts on an assertion
/// when a text misses the image altogether (a legend longer than the plot is tall).
void drawText(OIIO::ImageBuf& dst, int x, int y, const std::string& text, const char* font,
              const std::vector<float>& colour, OIIO::ImageBufAlgo::TextAlignX alignX = OIIO::ImageBufAlgo::TextAlignX::Left,
              OIIO::ImageBufAlgo::TextAlignY alignY = OIIO::ImageBufAlgo::TextAlignY::Baseline)
{
    if (dst.roi().contains(x, y))
        OIIO::ImageBufAlgo::render_text(dst, x, y, text, kFontSize, font, colour, alignX, alignY);
}

/// The first font OIIO finds: its default, often not installed, then DejaVu (Debian's default); nullptr for none.
const char* findFont()
{
    for (const char* candidate : {"", "DejaVuSans"}) {
        if (OIIO::ImageBufAlgo::text_size("v", kFontSize, candidate).defined())
            return candidate;
        OIIO::geterror();  // clear it: a missing font is not a failed plot
    }
    return nullptr;
}

/// Labels and legend, drawn only when OIIO finds a font: the plot is complete without them.
void drawLabels(OIIO::ImageBuf& dst, const LommelPlotLayout& layout, const std::vector<double>& u)
{
    namespace IBA = OIIO::ImageBufAlgo;
    const int textRow = layout.bottom + 4 + kFontSize;
    const char* font = findFont();
    if (!font)
        return;
    drawText(dst, layout.column(0.5 * layout.vmax), textRow + kFontSize, "v", font, kAxis, IBA::TextAlignX::Center);
    for (int k = 1; k * kPi <= layout.vmax; ++k)
        drawText(dst, layout.column(k * kPi), textRow, k == 1 ? std::string("pi") : OIIO::Strutil::sprintf("%dpi", k),
                 font, kAxis, IBA::TextAlignX::Center);
    for (int k = 0; k * kIntensityTick <= 1.0 + 1e-9; ++k)
        drawText(dst, layout.left - 6, layout.row(k * kIntensityTick), OIIO::Strutil::sprintf("%.1f", k * kIntensityTick),
                 font, kAxis, IBA::TextAlignX::Right, IBA::TextAlignY::Center);
    drawText(dst, layout.left, layout.top - 8, "I(u,v) / I0", font, kAxis);
    for (size_t i = 0; i < u.size(); ++i)
        drawText(dst, layout.right - 4, layout.top + kFontSize * int(i + 1), OIIO::Strutil::sprintf("u = %.4g", u[i]),
                 font, lommelPlotColour(i), IBA::TextAlignX::Right);
}

}  // namespace

int LommelPlotLayout::column(double v) const
{
    return left + int(std::lround((right - left) * v / vmax));
}

int LommelPlotLayout::row(double intensity) const
{
    return bottom - int(std::lround((bottom - top) * intensity));
}

LommelPlotLayout lommelPlotLayout(int width, int height, double vmax)
{
    LommelPlotLayout layout;
    layout.left = kMarginLeft;
    layout.right = width - 1 - kMarginRight;
    layout.top = kMarginTop;
    layout.bottom = height - 1 - kMarginBottom;
    layout.vmax = vmax;
    return layout;
}

std::vector<float> lommelPlotColour(size_t index)
{
    static const float palette[][3] = {{0.80f, 0.10f, 0.10f}, {0.10f, 0.45f, 0.85f}, {0.10f, 0.60f, 0.20f},
                                       {0.85f, 0.50f, 0.00f}, {0.55f, 0.15f, 0.70f}, {0.00f, 0.60f, 0.65f},
                                       {0.85f, 0.20f, 0.60f}, {0.45f, 0.35f, 0.10f}};
    const float* c = palette[index % (sizeof(palette) / sizeof(palette[0]))];
    return linearFromSrgb(c[0], c[1], c[2]);
}

namespace {

/// Why a plot of these cannot be drawn; "" when it can.
std::string plotProblem(const std::vector<double>& u, double vmax, int width, int height, uint64_t maxMemory_bytes)
{
    const LommelPlotLayout layout = lommelPlotLayout(width, height, vmax);
    if (layout.right - layout.left < kMinPlotSide || layout.bottom - layout.top < kMinPlotSide)
        return OIIO::Strutil::fmt::format("a {}x{} image leaves no room for the plot", width, height);
    if (width > kLargestPlotSide || height > kLargestPlotSide)
        return OIIO::Strutil::fmt::format("a {}x{} plot is larger than {} pixels a side", width, height,
                                          kLargestPlotSide);
    if (!(vmax > 0.0 && vmax <= kLargestVmax))
        return OIIO::Strutil::fmt::format("vmax={} must lie in (0, {}]", vmax, kLargestVmax);
    if (u.empty() || u.size() > kMostCurves)
        return OIIO::Strutil::fmt::format("{} values of u: a plot holds 1 to {} curves", u.size(), kMostCurves);
    if (!std::all_of(u.begin(), u.end(), [](double x) { return std::isfinite(x); }))
        return "every u must be a finite number";
    return memoryLimitProblem(OIIO::Strutil::fmt::format("a {}x{} plot", width, height),
                              double(width) * height * 3 * sizeof(float), maxMemory_bytes);
}

}  // namespace

bool plotLommelProfiles(OIIO::ImageBuf& dst, const std::vector<double>& u, double vmax, int width, int height,
                        uint64_t maxMemory_bytes)
{
    if (const std::string problem = plotProblem(u, vmax, width, height, maxMemory_bytes); !problem.empty()) {
        dst.errorfmt("plotLommelProfiles: {}", problem);
        return false;
    }
    const LommelPlotLayout layout = lommelPlotLayout(width, height, vmax);
    OIIO::ImageBuf plot(OIIO::ImageSpec(width, height, 3, OIIO::TypeFloat));
    if (const std::string problem = detail::allocationProblem(plot); !problem.empty()) {
        dst.errorfmt("plotLommelProfiles: {}", problem);
        return false;
    }
    OIIO::ImageBufAlgo::fill(plot, kWhite);
    drawAxes(plot, layout);
    for (size_t i = 0; i < u.size(); ++i)
        drawCurve(plot, layout, u[i], lommelPlotColour(i));
    drawLabels(plot, layout, u);
    dst = std::move(plot);
    return true;
}

}  // namespace focus
