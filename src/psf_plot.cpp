#include "focus/psf_plot.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>

#include "focus/lommel.h"

namespace focus {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMarginLeft = 48, kMarginRight = 16, kMarginTop = 16, kMarginBottom = 36;
constexpr int kMinPlotSide = 16;
constexpr int kFontSize = 14;
constexpr double kIntensityTick = 0.2;

const float kWhite[3] = {1.0f, 1.0f, 1.0f};
const float kAxis[3] = {0.0f, 0.0f, 0.0f};
const float kGrid[3] = {0.85f, 0.85f, 0.85f};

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
        OIIO::ImageBufAlgo::render_line(dst, lastX, lastY, x, y, colour, true);
        lastX = x;
        lastY = y;
    }
}

/// Labels and legend, drawn only when OIIO finds a font: the plot is complete without them.
void drawLabels(OIIO::ImageBuf& dst, const LommelPlotLayout& layout, const std::vector<double>& u)
{
    namespace IBA = OIIO::ImageBufAlgo;
    const int textRow = layout.bottom + 4 + kFontSize;
    if (!IBA::render_text(dst, layout.right, textRow, "v", kFontSize, "", kAxis, IBA::TextAlignX::Right)) {
        dst.geterror();  // no font: clear the error, keep the plot
        return;
    }
    for (int k = 1; k * kPi <= layout.vmax; ++k)
        IBA::render_text(dst, layout.column(k * kPi), textRow, OIIO::Strutil::sprintf("%d\xcf\x80", k), kFontSize,
                         "", kAxis, IBA::TextAlignX::Center);
    for (int k = 0; k * kIntensityTick <= 1.0 + 1e-9; ++k)
        IBA::render_text(dst, layout.left - 6, layout.row(k * kIntensityTick), OIIO::Strutil::sprintf("%.1f", k * kIntensityTick),
                         kFontSize, "", kAxis, IBA::TextAlignX::Right, IBA::TextAlignY::Center);
    for (size_t i = 0; i < u.size(); ++i) {
        const int y = layout.top + kFontSize * int(i + 1);
        IBA::render_text(dst, layout.right - 4, y, OIIO::Strutil::sprintf("u = %.4g", u[i]), kFontSize, "",
                         lommelPlotColour(i), IBA::TextAlignX::Right);
    }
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
    return {c[0], c[1], c[2]};
}

bool plotLommelProfiles(OIIO::ImageBuf& dst, const std::vector<double>& u, double vmax, int width, int height)
{
    const LommelPlotLayout layout = lommelPlotLayout(width, height, vmax);
    if (layout.right - layout.left < kMinPlotSide || layout.bottom - layout.top < kMinPlotSide) {
        dst.errorfmt("plotLommelProfiles: a {}x{} image leaves no room for the plot", width, height);
        return false;
    }
    if (!(vmax > 0.0) || !std::isfinite(vmax)) {
        dst.errorfmt("plotLommelProfiles: vmax={} must be positive", vmax);
        return false;
    }
    if (u.empty()) {
        dst.errorfmt("plotLommelProfiles: no u to plot");
        return false;
    }
    dst.reset(OIIO::ImageSpec(width, height, 3, OIIO::TypeFloat));
    OIIO::ImageBufAlgo::fill(dst, kWhite);
    drawAxes(dst, layout);
    for (size_t i = 0; i < u.size(); ++i)
        drawCurve(dst, layout, u[i], lommelPlotColour(i));
    drawLabels(dst, layout, u);
    return true;
}

}  // namespace focus
