#include "defocus/slabs.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "focus/defocus.h"

namespace focus::detail {

namespace {

/// Far slabs whose edges are tabled: at κ = 1/8 they reach radii of e⁸ times the knee's.
constexpr int kFarEdges = 64;
/// Relative distance from an edge within which the logarithm decides: far above its rounding error (~10⁻¹⁵).
constexpr double kEdgeTolerance = 1e-9;

/// int(std::lround(u)) of u ≥ 0 (half away from zero), without the library call where u fits an int.
int roundHalfUp(double u)
{
    if (!(u < double(std::numeric_limits<int>::max())))
        return int(std::lround(u));  // a slab width far below a pixel's: as lround has it
    const double whole = std::floor(u);
    return int(whole) + (u - whole >= 0.5 ? 1 : 0);
}

}  // namespace

SlabScale::SlabScale(double width_px, double relativeWidth)
    : width_px_(width_px), relativeWidth_(relativeWidth), knee_px_(width_px / relativeWidth),
      farFirst_(int(std::lround(position(knee_px_))))
{
    for (int i = 0; i < kFarEdges; ++i)
        farEdges_.push_back(radiusAt(farFirst_ + i + 0.5));
}

int SlabScale::slab(double radius_px) const
{
    const double a = std::abs(radius_px);
    int k;
    if (a <= knee_px_)
        k = roundHalfUp(a / width_px_);
    else if (a > knee_px_)
        k = farSlab(a);
    else
        return int(std::lround(position(radius_px)));  // NaN, as lround has it
    return radius_px < 0.0 ? -k : k;
}

int SlabScale::farSlab(double a) const
{
    const auto above = std::upper_bound(farEdges_.begin(), farEdges_.end(), a);
    const size_t below = size_t(above - farEdges_.begin());
    const bool nearEdge = (above != farEdges_.end() && *above - a <= kEdgeTolerance * a)
                          || (below > 0 && a - farEdges_[below - 1] <= kEdgeTolerance * a);
    if (above == farEdges_.end() || nearEdge)
        return int(std::lround(position(a)));
    return farFirst_ + int(below);
}

double SlabScale::position(double r) const
{
    const double a = std::abs(r);
    const double u = a <= knee_px_ ? a / width_px_ : (1.0 + std::log(a / knee_px_)) / relativeWidth_;
    return std::copysign(u, r);
}

double SlabScale::radiusAt(double u) const
{
    const double a = std::abs(u);
    const double r = a <= knee_px_ / width_px_ ? a * width_px_ : knee_px_ * std::exp(a * relativeWidth_ - 1.0);
    return std::copysign(r, u);
}

DepthCoc::DepthCoc(const Lens& lens, int inputWidth_px, int supersample)
    : supersample_(supersample), unit_mm_(millimetresPer(lens.sceneUnits)),
      inverseFocus_per_mm_(1.0 / lens.focusDistance_mm),
      apertureFilm_mm2_(lens.apertureDiameter_mm() * filmDistance_mm(lens)),
      pixels_per_mm_(pixelsPerMillimetre(lens, inputWidth_px)),
      infinityRadius_px_(0.5 * signedCircleOfConfusion_px(lens, std::numeric_limits<double>::infinity(), inputWidth_px)
                         / supersample),
      focusDepth_(lens.focusDistance_mm / unit_mm_)
{
}

double DepthCoc::depth(double radius_px) const
{
    if (radius_px >= infinityRadius_px_)
        return std::numeric_limits<double>::infinity();
    return focusDepth_ / (1.0 - radius_px / infinityRadius_px_);
}

}  // namespace focus::detail
