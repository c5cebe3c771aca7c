#include "math/polygon_clip.h"

#include <cmath>

namespace focus::detail {
namespace {

/// Keeps the part of `polygon` where side(p) ≥ 0; side is affine along every edge, so the crossing is exact.
template <typename Side>
std::vector<Point2> clipAgainst(const std::vector<Point2>& polygon, Side side)
{
    std::vector<Point2> kept;
    for (size_t i = 0; i < polygon.size(); ++i) {
        const Point2& a = polygon[i];
        const Point2& b = polygon[(i + 1) % polygon.size()];
        const double sa = side(a), sb = side(b);
        if (sa >= 0.0)
            kept.push_back(a);
        if ((sa >= 0.0) != (sb >= 0.0)) {
            const double t = sa / (sa - sb);
            kept.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
        }
    }
    return kept;
}

double shoelaceArea(const std::vector<Point2>& polygon)
{
    double twiceArea = 0.0;
    for (size_t i = 0; i < polygon.size(); ++i) {
        const Point2& a = polygon[i];
        const Point2& b = polygon[(i + 1) % polygon.size()];
        twiceArea += a.x * b.y - b.x * a.y;
    }
    return 0.5 * std::abs(twiceArea);
}

}  // namespace

double polygonAreaInRect(const std::vector<Point2>& polygon, const Rect& rect)
{
    std::vector<Point2> clipped = clipAgainst(polygon, [&](const Point2& p) { return p.x - rect.x0; });
    clipped = clipAgainst(clipped, [&](const Point2& p) { return rect.x1 - p.x; });
    clipped = clipAgainst(clipped, [&](const Point2& p) { return p.y - rect.y0; });
    clipped = clipAgainst(clipped, [&](const Point2& p) { return rect.y1 - p.y; });
    return shoelaceArea(clipped);
}

}  // namespace focus::detail
