#include "focus/camera.h"

#include <OpenImageIO/strutil.h>

#include <cmath>

namespace focus {

std::string describeLensValue(LensValue value)
{
    switch (value) {
    case LensValue::FocalLength: return "focal length (focalLength)";
    case LensValue::FilmBack: return "film back (focus:sensorWidth, or worldToNDC and worldToCamera)";
    case LensValue::FNumber: return "f-number (aperture)";
    case LensValue::FocusDistance: return "focus distance (focus)";
    }
    return "";
}

namespace {

std::optional<Imath::M44d> matrixAttribute(const OIIO::ImageSpec& spec, const char* name)
{
    const OIIO::ParamValue* p = spec.find_attribute(name, OIIO::TypeMatrix44);
    if (!p)
        return std::nullopt;
    return Imath::M44d(*static_cast<const Imath::M44f*>(p->data()));
}

/// A positive finite float attribute, or nullopt.
std::optional<double> positiveAttribute(const OIIO::ImageSpec& spec, const char* name)
{
    const double v = spec.get_float_attribute(name, -1.0f);
    return std::isfinite(v) && v > 0.0 ? std::optional<double>(v) : std::nullopt;
}

}  // namespace

std::optional<Imath::M44d> cameraToNDC(const OIIO::ImageSpec& spec)
{
    const auto worldToCamera = matrixAttribute(spec, "worldToCamera");
    const auto worldToNDC = matrixAttribute(spec, "worldToNDC");
    if (!worldToCamera || !worldToNDC)
        return std::nullopt;
    // A point p of camera space is p · worldToCamera⁻¹ in the world and p · worldToCamera⁻¹ · worldToNDC in NDC.
    const Imath::M44d projection = worldToCamera->inverse() * *worldToNDC;
    // Perspective: w = ±z (column 3 is (0, 0, ±1, 0)) and x/w grows with x (m[0][0] ≠ 0).
    if (projection[2][3] == 0.0 || projection[0][0] == 0.0 || projection[1][1] == 0.0)
        return std::nullopt;
    return projection;
}

std::optional<double> filmWidthOverFocal(const OIIO::ImageSpec& spec)
{
    if (const auto projection = cameraToNDC(spec))
        // NDC x = m00·(x/z)/m23 + …, and NDC x spans the display window once: its width at z = 1 is m23/m00.
        return std::abs((*projection)[2][3] / (*projection)[0][0]);
    const auto focal = positiveAttribute(spec, "focalLength");
    const auto sensor = positiveAttribute(spec, "focus:sensorWidth");
    if (focal && sensor)
        return *sensor / *focal;
    return std::nullopt;
}

double pixelAspectRatio(const OIIO::ImageSpec& spec)
{
    if (const auto projection = cameraToNDC(spec)) {
        // One pixel spans 1/(W·|m00/m23|) across and 1/(H·|m11/m23|) down at z = 1.
        const double across = 1.0 / (spec.full_width * std::abs((*projection)[0][0]));
        const double down = 1.0 / (spec.full_height * std::abs((*projection)[1][1]));
        return across / down;
    }
    return positiveAttribute(spec, "PixelAspectRatio").value_or(1.0);
}

std::vector<LensValue> applyHeaderCamera(const OIIO::ImageSpec& spec, Lens& lens)
{
    std::vector<LensValue> missing;
    auto focal = positiveAttribute(spec, "focalLength");
    auto sensor = positiveAttribute(spec, "focus:sensorWidth");
    if (const auto ratio = filmWidthOverFocal(spec)) {  // any two of focal, film back and their ratio give the third
        if (focal && !sensor)
            sensor = *focal * *ratio;
        else if (sensor && !focal)
            focal = *sensor / *ratio;
    }
    if (focal)
        lens.focalLength_mm = *focal;
    else
        missing.push_back(LensValue::FocalLength);
    if (sensor)
        lens.sensorWidth_mm = *sensor;
    if (const auto fit = parseSensorFit(spec.get_string_attribute("focus:sensorFit"));
        fit && positiveAttribute(spec, "focus:sensorWidth"))
        lens.sensorFit = *fit;  // the field of view's film back is the width
    if (!sensor)
        missing.push_back(LensValue::FilmBack);
    if (const auto n = positiveAttribute(spec, "FNumber"))
        lens.fNumber = *n;
    else
        missing.push_back(LensValue::FNumber);
    if (const auto focus_m = positiveAttribute(spec, "focus"))
        lens.focusDistance_mm = *focus_m * 1000.0;  // OpenEXR's focus is in metres
    else
        missing.push_back(LensValue::FocusDistance);
    if (const auto units = parseLengthUnit(spec.get_string_attribute("focus:sceneUnits")))
        lens.sceneUnits = *units;
    const std::string model = spec.get_string_attribute("focus:cocModel");
    if (model == "potmesil" || model == "fov")
        lens.cocModel = model == "potmesil" ? CocModel::Potmesil : CocModel::FixedFieldOfView;
    return missing;
}

void writeLensAttributes(OIIO::ImageSpec& spec, const Lens& lens)
{
    spec.attribute("focalLength", float(lens.focalLength_mm));
    spec.attribute("FNumber", float(lens.fNumber));
    spec.attribute("focus", float(lens.focusDistance_mm / 1000.0));
    spec.attribute("focus:sensorWidth", float(lens.sensorWidth_mm));
    spec.attribute("focus:sceneUnits", lengthUnitName(lens.sceneUnits));
    spec.attribute("focus:cocModel", lens.cocModel == CocModel::Potmesil ? "potmesil" : "fov");
    spec.attribute("focus:sensorFit", sensorFitName(lens.sensorFit));
}

bool lensFromHeader(const OIIO::ImageSpec& spec, Lens& lens, std::string* error)
{
    const std::vector<LensValue> missing = applyHeaderCamera(spec, lens);
    if (missing.empty())
        return true;
    std::vector<std::string> names;
    for (LensValue v : missing)
        names.push_back(describeLensValue(v));
    if (error)
        *error = "the image's header has no " + OIIO::Strutil::join(names, ", no ");
    return false;
}

}  // namespace focus
