#include "psf/pixel_integration.h"

#include <algorithm>
#include <cmath>

namespace focus::detail {
namespace {

/// Area of the disc of radius r about the origin inside [a0, a1] × [b0, b1], for 0 ≤ a0 ≤ a1 and 0 ≤ b0 ≤ b1.
/// Over x the circle's height h(x) = √(r² − x²) falls: the strip is full (b1 − b0) while h ≥ b1, up to
/// x = √(r² − b1²), then holds h − b0 up to x = √(r² − b0²). Two arcsines, where inclusion–exclusion of
/// quarter discs takes up to eight.
double quadrantPieceArea(double r, double a0, double a1, double b0, double b1)
{
    if (r <= b0)
        return 0.0;
    const double full = std::clamp(std::sqrt(std::max(0.0, r * r - b1 * b1)), a0, a1);
    const double partial = std::clamp(std::sqrt(r * r - b0 * b0), a0, a1);
    const auto underCircle = [r](double x) {  // ∫₀ˣ √(r² − t²) dt
        return 0.5 * (x * std::sqrt(std::max(0.0, r * r - x * x)) + r * r * std::asin(std::min(1.0, x / r)));
    };
    return (b1 - b0) * (full - a0) + underCircle(partial) - underCircle(full) - b0 * (partial - full);
}

}  // namespace

double nearestDistance(const Rect& rect)
{
    const double x = std::max({rect.x0, -rect.x1, 0.0});
    const double y = std::max({rect.y0, -rect.y1, 0.0});
    return std::hypot(x, y);
}

double farthestDistance(const Rect& rect)
{
    return std::hypot(std::max(std::abs(rect.x0), std::abs(rect.x1)), std::max(std::abs(rect.y0), std::abs(rect.y1)));
}

Rect pixelRect(int dx, int dy, double offsetX_px, double offsetY_px)
{
    return {dx - 0.5 - offsetX_px, dx + 0.5 - offsetX_px, dy - 0.5 - offsetY_px, dy + 0.5 - offsetY_px};
}

Rect unstretched(const Rect& rect, double aspect)
{
    return {rect.x0 / aspect, rect.x1 / aspect, rect.y0, rect.y1};
}

double discAreaInRect(double r, const Rect& rect)
{
    if (r <= 0.0)
        return 0.0;
    // The disc is symmetric in both axes: fold the parts of the rectangle in each quadrant into the first.
    const double xPieces[2][2] = {{std::max(rect.x0, 0.0), std::max(rect.x1, 0.0)},
                                  {std::max(-rect.x1, 0.0), std::max(-rect.x0, 0.0)}};
    const double yPieces[2][2] = {{std::max(rect.y0, 0.0), std::max(rect.y1, 0.0)},
                                  {std::max(-rect.y1, 0.0), std::max(-rect.y0, 0.0)}};
    double area = 0.0;
    for (const auto& x : xPieces)
        for (const auto& y : yPieces)
            if (x[1] > x[0] && y[1] > y[0])
                area += quadrantPieceArea(r, x[0], x[1], y[0], y[1]);
    return area;
}

int tableRadiusFor(double support_px, double offsetX_px, double offsetY_px)
{
    // Pixel d spans [d − ½, d + ½]: it is needed while d − ½ < |offset| + support.
    const double reach = support_px + std::max(std::abs(offsetX_px), std::abs(offsetY_px));
    return std::max(0, int(std::ceil(reach - 0.5)));
}

void makePointTable(PsfTable& table)
{
    table.resize(0);
    table.weights[0] = 1.0f;
}

void fillTable(double support_px, double offsetX_px, double offsetY_px, TableSymmetry symmetry,
               const std::function<double(const Rect&)>& pixelWeight, PsfTable& table)
{
    table.resize(tableRadiusFor(support_px, offsetX_px, offsetY_px));
    const int radius = table.radius, width = table.width();
    const bool mirror = symmetry != TableSymmetry::None && offsetX_px == 0.0 && offsetY_px == 0.0;
    const bool transpose = symmetry == TableSymmetry::Octant && offsetX_px == offsetY_px;
    const auto set = [&](int dx, int dy, float weight) {
        table.weights[size_t(dy + radius) * size_t(width) + size_t(dx + radius)] = weight;
        if (mirror) {
            table.weights[size_t(dy + radius) * size_t(width) + size_t(-dx + radius)] = weight;
            table.weights[size_t(-dy + radius) * size_t(width) + size_t(dx + radius)] = weight;
            table.weights[size_t(-dy + radius) * size_t(width) + size_t(-dx + radius)] = weight;
        }
    };
    const int first = mirror ? 0 : -radius;
    for (int dy = first; dy <= radius; ++dy)
        for (int dx = transpose ? std::max(first, dy) : first; dx <= radius; ++dx) {
            const float weight = float(pixelWeight(pixelRect(dx, dy, offsetX_px, offsetY_px)));
            set(dx, dy, weight);
            if (transpose)
                set(dy, dx, weight);
        }
}

double integrateProfileOverRect(const RadialProfile& profile, const Rect& rect)
{
    // Only the shells between the rectangle's nearest and farthest points change A_rect.
    const double dr = profile.step_px;
    const size_t first = size_t(nearestDistance(rect) / dr);
    const size_t last = std::min(profile.shells(), size_t(farthestDistance(rect) / dr) + 1);
    if (first >= last)
        return 0.0;
    double sum = 0.0;
    double innerArea = discAreaInRect(double(first) * dr, rect);
    for (size_t k = first; k < last; ++k) {
        const double middleArea = discAreaInRect((double(k) + 0.5) * dr, rect);
        const double outerArea = discAreaInRect(double(k + 1) * dr, rect);
        // ∫₀¹ I(t) A'(t) dt with A(t) = A0 + αt + βt² through the three areas, β = 2 (A0 + A1 − 2 Am):
        // (A1 − A0) · mean + 2β · tilt, the shell's area times its mean intensity plus the correlation of I
        // with the arc length's slope (without it the error is I'·L'·dr³/12 per shell).
        sum += profile.mean[k] * (outerArea - innerArea)
               + 4.0 * profile.tilt[k] * (innerArea + outerArea - 2.0 * middleArea);
        innerArea = outerArea;
    }
    return sum;
}

}  // namespace focus::detail
