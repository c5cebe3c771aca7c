// The sRGB transfer function, for the few places that meet display-encoded values outside the OCIO pipeline.
#pragma once
#include <cmath>

namespace focus::detail {

/// IEC 61966-2-1: an sRGB-encoded value in [0, 1] to linear light.
inline float srgbToLinear(float encoded)
{
    return encoded <= 0.04045f ? encoded / 12.92f : std::pow((encoded + 0.055f) / 1.055f, 2.4f);
}

}  // namespace focus::detail
