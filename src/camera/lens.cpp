#include "focus/lens.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace focus {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();

bool positiveFinite(double x) { return std::isfinite(x) && x > 0.0; }
}  // namespace

std::string validateLens(const Lens& lens)
{
    std::ostringstream why;
    if (!positiveFinite(lens.focalLength_mm))
        why << "focal length must be a positive number of mm (got " << lens.focalLength_mm << ")";
    else if (!positiveFinite(lens.fNumber))
        why << "f-number must be positive (got " << lens.fNumber << ")";
    else if (!positiveFinite(lens.sensorWidth_mm))
        why << "film-back width must be a positive number of mm (got " << lens.sensorWidth_mm << ")";
    else if (!(lens.focusDistance_mm > lens.focalLength_mm) || std::isnan(lens.focusDistance_mm))
        why << "focus distance (" << lens.focusDistance_mm << " mm) must lie beyond the focal length ("
            << lens.focalLength_mm << " mm): a real image needs D > F (eq. 8)";
    else if (!(lens.acceptableCoc_mm >= 0.0) || !std::isfinite(lens.acceptableCoc_mm))
        why << "coc criterion must be ≥ 0 mm (got " << lens.acceptableCoc_mm << ")";
    return why.str();
}

double imageDistance_mm(const Lens& lens, double objectDistance_mm)
{
    // Eq. 2 solved for V (eq. 8): V = F·D / (D − F).
    const double F = lens.focalLength_mm;
    if (std::isinf(objectDistance_mm))
        return F;
    return F * objectDistance_mm / (objectDistance_mm - F);
}

double signedCircleOfConfusion_mm(const Lens& lens, double depth_mm)
{
    const double aperture = lens.apertureDiameter_mm();
    // (1/z_f − 1/z) is positive behind the focus plane; both models share it:
    //  FixedFieldOfView: C = (F/n)·F·|1/z − 1/z_f|   (film at F, the pinhole render's scale)
    //  Potmesil (eq. 9): C = |V_D − V_P|·(F/n)/V_D = (F/n)·V_P·|1/z − 1/z_f|   (film at V_P)
    const double defocus = 1.0 / lens.focusDistance_mm - 1.0 / depth_mm;
    return aperture * filmDistance_mm(lens) * defocus;
}

double filmDistance_mm(const Lens& lens)
{
    return lens.cocModel == CocModel::Potmesil ? imageDistance_mm(lens, lens.focusDistance_mm) : lens.focalLength_mm;
}

double circleOfConfusion_mm(const Lens& lens, double depth_mm)
{
    return std::abs(signedCircleOfConfusion_mm(lens, depth_mm));
}

double pixelsPerMillimetre(const Lens& lens, int imageWidth_px)
{
    return double(imageWidth_px) / lens.sensorWidth_mm;
}

double signedCircleOfConfusion_px(const Lens& lens, double depth_mm, int imageWidth_px)
{
    return signedCircleOfConfusion_mm(lens, depth_mm) * pixelsPerMillimetre(lens, imageWidth_px);
}

double circleOfConfusion_px(const Lens& lens, double depth_mm, int imageWidth_px)
{
    return std::abs(signedCircleOfConfusion_px(lens, depth_mm, imageWidth_px));
}

double hyperfocalDistance_mm(const Lens& lens)
{
    const double F = lens.focalLength_mm;
    if (lens.acceptableCoc_mm <= 0.0)
        return lens.apertureDiameter_mm() * 1000.0;  // §2.2 observation (1): H ≈ (F/n)·1000
    return F * F / (lens.fNumber * lens.acceptableCoc_mm) + F;
}

DepthOfField depthOfField(const Lens& lens)
{
    const double H = hyperfocalDistance_mm(lens);
    const double D = lens.focusDistance_mm;
    DepthOfField dof{H, 0.0, kInfinity, kInfinity};
    if (lens.acceptableCoc_mm <= 0.0) {
        // Eqs. 6 and 7 (equivalently 4 and 5 with H = (F/n)·1000).
        dof.near_mm = D * H / (H + D);
        dof.far_mm = H > D ? D * H / (H - D) : kInfinity;
    } else {
        // The same similar triangles with the film-plane criterion and H = F²/(n·c) + F.
        const double F = lens.focalLength_mm;
        dof.near_mm = D * (H - F) / (H + D - 2.0 * F);
        dof.far_mm = H > D ? D * (H - F) / (H - D) : kInfinity;
    }
    dof.depth_mm = dof.far_mm - dof.near_mm;
    return dof;
}

double sceneToMillimetres(const Lens& lens, double sceneDepth)
{
    return sceneDepth * millimetresPer(lens.sceneUnits);
}

std::optional<SensorFit> parseSensorFit(const std::string& name)
{
    if (name == "horizontal") return SensorFit::Horizontal;
    if (name == "vertical") return SensorFit::Vertical;
    if (name == "auto") return SensorFit::Auto;
    return std::nullopt;
}

const char* sensorFitName(SensorFit fit)
{
    switch (fit) {
    case SensorFit::Horizontal: return "horizontal";
    case SensorFit::Vertical: return "vertical";
    case SensorFit::Auto: return "auto";
    }
    return "";
}

Lens lensForImage(const Lens& lens, int width_px, int height_px)
{
    Lens resolved = lens;
    const bool spansHeight = lens.sensorFit == SensorFit::Vertical
                             || (lens.sensorFit == SensorFit::Auto && height_px > width_px);
    if (spansHeight && height_px > 0)
        resolved.sensorWidth_mm = lens.sensorWidth_mm * width_px / height_px;
    resolved.sensorFit = SensorFit::Horizontal;
    return resolved;
}

}  // namespace focus
