#include "detail/slabs.h"

#include <cmath>
#include <limits>

#include "focus/defocus.h"

namespace focus::detail {

SlabScale::SlabScale(double width_px, double relativeWidth)
    : width_px_(width_px), relativeWidth_(relativeWidth), knee_px_(width_px / relativeWidth)
{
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

int SlabScale::slab(double radius_px) const { return int(std::lround(position(radius_px))); }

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
