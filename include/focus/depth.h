// How a renderer stored depth, and its conversion to the planar depth the lens model takes (Potmesil &
// Chakravarty's z′: distance along the optical axis, eq. 9), in the lens's scene units.
#pragma once
#include <optional>
#include <string>

#include <OpenImageIO/imagebuf.h>

#include "focus/lens.h"
#include "focus/units.h"

namespace focus {

enum class DepthMode {
    Planar,      ///< z: distance along the optical axis (OpenEXR's Z, the default)
    Radial,      ///< distance from the eye along the pixel's ray
    Inverse,     ///< 1/z, as Nuke stores it (0 = infinitely far)
    Normalized,  ///< v in [0, 1] mapped linearly to [near, far]
};

/// "z", "radial", "inverse", "normalized"; nullopt otherwise.
std::optional<DepthMode> parseDepthMode(const std::string& name);

struct DepthInterpretation {
    DepthMode mode = DepthMode::Planar;
    double near = 0.0;  ///< Normalized: the depth v = 0 stands for, in `units`
    double far = 0.0;   ///< Normalized: the depth v = 1 stands for, in `units`
    /// The unit the stored depth is in; nullopt: the lens's scene units.
    std::optional<LengthUnit> units;
    /// Flat images: the depth channel holds α·z (filtered with the colour at anti-aliased edges), so z = value/α.
    bool premultiplied = false;

    bool isIdentity() const { return mode == DepthMode::Planar && !units && !premultiplied; }
};

/// Empty when `depth` can be applied; otherwise which value is wrong.
std::string validateDepthInterpretation(const DepthInterpretation& depth);

/// Turns stored depth values of an image into planar depth in lens.sceneUnits. Radial depth needs the camera:
/// the pixel's ray makes an angle with the optical axis that the lens's field of view (focal length over film
/// back, the principal point at the display window's centre) and the image's pixel aspect ratio give.
class DepthDecoder {
public:
    DepthDecoder(const DepthInterpretation& depth, const Lens& lens, const OIIO::ImageSpec& spec);

    /// Planar depth of stored value `stored` at pixel (x, y); +inf for "infinitely far", NaN when unusable.
    /// `alpha` is used only when premultiplied.
    double planar(double stored, int x, int y, double alpha = 1.0) const;

private:
    DepthInterpretation depth_;
    double toLensUnits_ = 1.0;  ///< stored unit → lens unit
    double focal_px_ = 1.0;     ///< horizontal focal length in pixels of the display window
    double pixelAspect_ = 1.0;
    double centreX_ = 0.0, centreY_ = 0.0;
};

/// dst ← src with its depth channel `depthChannel` converted to planar depth in lens.sceneUnits (all other
/// channels copied), float. Flat images only.
bool convertDepth(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, int depthChannel, const DepthInterpretation& depth,
                  const Lens& lens, OIIO::ROI roi = {}, int nthreads = 0);

}  // namespace focus
