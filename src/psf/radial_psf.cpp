#include "psf/radial_psf.h"

#include <algorithm>
#include <cmath>

namespace focus::detail {

double RadialPsf::intensity(double x_px, double y_px, double cocRadius_px) const
{
    if (isPoint(cocRadius_px))
        return pointIntensity(x_px, y_px);
    return radialIntensity(std::hypot(x_px / aspect_, y_px), cocRadius_px);
}

double RadialPsf::supportRadius_px(double cocRadius_px) const
{
    return radialSupport_px(cocRadius_px) * std::max(aspect_, 1.0);
}

void RadialPsf::integrateOverPixels(double cocRadius_px, double offsetX_px, double offsetY_px,
                                    PsfTable& table) const
{
    if (isPoint(cocRadius_px)) {
        makePointTable(table);
        return;
    }
    const std::shared_ptr<const RadialProfile> shells = cachedProfile(cocRadius_px);
    // Eq. 23 over the x-stretched kernel: each pixel seen in the kernel's unstretched frame, times aspect.
    const auto pixelWeight = [&](const Rect& pixel) {
        return aspect_ * integrateProfileOverRect(*shells, unstretched(pixel, aspect_));
    };
    fillTable(supportRadius_px(cocRadius_px), offsetX_px, offsetY_px,
              aspect_ == 1.0 ? TableSymmetry::Octant : TableSymmetry::Quadrant, pixelWeight, table);
}

std::shared_ptr<const RadialProfile> RadialPsf::cachedProfile(double cocRadius_px) const
{
    {
        const std::lock_guard<std::mutex> lock(cacheMutex_);
        for (const auto& [radius, shells] : cache_)
            if (radius == cocRadius_px)
                return shells;
    }
    // Integrated outside the lock, so threads working on other radii do not wait for it.
    auto shells = std::make_shared<const RadialProfile>(profile(cocRadius_px));
    const std::lock_guard<std::mutex> lock(cacheMutex_);
    if (cache_.size() == kCachedProfiles)
        cache_.erase(cache_.begin());
    cache_.emplace_back(cocRadius_px, shells);
    return shells;
}

}  // namespace focus::detail
