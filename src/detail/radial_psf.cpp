#include "detail/radial_psf.h"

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
    const RadialProfile shells = profile(cocRadius_px);
    // Eq. 23 over the x-stretched kernel: each pixel seen in the kernel's unstretched frame, times aspect.
    const auto pixelWeight = [&](const Rect& pixel) {
        return aspect_ * integrateProfileOverRect(shells, unstretched(pixel, aspect_));
    };
    fillTable(supportRadius_px(cocRadius_px), offsetX_px, offsetY_px, true, pixelWeight, table);
}

}  // namespace focus::detail
