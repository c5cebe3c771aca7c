// --lens sets the lens for the commands after it; --lensinfo prints its depth-of-field figures as JSON.
#include "focus/cli/command.h"
#include "focus/camera.h"
#include "focus/lens.h"

#include <OpenImageIO/strutil.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <ostream>

namespace {

const std::vector<std::pair<std::string, std::string>> kLensModifiers = {
    {"focal", "focal length, mm"},
    {"fstop", "aperture number n (the lens diameter is focal/n)"},
    {"focus", "focus distance, in scene units"},
    {"units", "scene units of depth and focus: m (default), cm, mm, in, ft"},
    {"sensor", "film back, mm, along the side fit= names (default 36)"},
    {"fit", "the image side sensor= spans: horizontal (default), vertical, or auto (the larger, Blender's default)"},
    {"model", "circle of confusion: fov (default: the render's field of view is kept) or potmesil (eq. 9)"},
    {"coc", "film-plane circle (mm) for the depth-of-field limits; default: the paper's D/1000"},
};

bool applyNumber(const focus::Modifiers& m, const char* key, double& value, std::string& why)
{
    return m.getNumber(key, value, &why);
}

/// Applies the lens modifiers to `lens`. focus= is in scene units, so units= is read first.
bool applyLensModifiers(const focus::Modifiers& m, focus::Lens& lens, std::string& why)
{
    std::string units = focus::lengthUnitName(lens.sceneUnits);
    if (!m.getChoice("units", {"m", "cm", "mm", "in", "ft"}, units, &why))
        return false;
    lens.sceneUnits = *focus::parseLengthUnit(units);
    double focusInScene = lens.focusDistance_mm / focus::millimetresPer(lens.sceneUnits);
    if (!applyNumber(m, "focal", lens.focalLength_mm, why) || !applyNumber(m, "fstop", lens.fNumber, why)
        || !applyNumber(m, "sensor", lens.sensorWidth_mm, why) || !applyNumber(m, "coc", lens.acceptableCoc_mm, why)
        || !applyNumber(m, "focus", focusInScene, why))
        return false;
    lens.focusDistance_mm = focus::sceneToMillimetres(lens, focusInScene);
    std::string fit = focus::sensorFitName(lens.sensorFit);
    if (!m.getChoice("fit", {"horizontal", "vertical", "auto"}, fit, &why))
        return false;
    lens.sensorFit = *focus::parseSensorFit(fit);
    std::string model;
    if (!m.getChoice("model", {"fov", "default", "potmesil"}, model, &why))
        return false;
    if (!model.empty())
        lens.cocModel = model == "potmesil" ? focus::CocModel::Potmesil : focus::CocModel::FixedFieldOfView;
    why = focus::validateLens(lens);
    return why.empty();
}

nlohmann::json finiteOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json lensReport(const focus::Lens& lens)
{
    const focus::DepthOfField dof = focus::depthOfField(lens);
    const double unit_mm = focus::millimetresPer(lens.sceneUnits);
    nlohmann::json j;
    j["focal_length_mm"] = lens.focalLength_mm;
    j["fstop"] = lens.fNumber;
    j["aperture_diameter_mm"] = lens.apertureDiameter_mm();
    j["focus_distance_mm"] = lens.focusDistance_mm;
    j["sensor_width_mm"] = lens.sensorWidth_mm;
    j["sensor_fit"] = focus::sensorFitName(lens.sensorFit);
    j["units"] = focus::lengthUnitName(lens.sceneUnits);
    j["model"] = lens.cocModel == focus::CocModel::Potmesil ? "potmesil" : "fov";
    j["coc_criterion"] = lens.acceptableCoc_mm > 0 ? nlohmann::json(lens.acceptableCoc_mm) : nlohmann::json("D/1000");
    j["hyperfocal_mm"] = dof.hyperfocal_mm;
    j["near_mm"] = finiteOrNull(dof.near_mm);
    j["far_mm"] = finiteOrNull(dof.far_mm);
    j["depth_of_field_mm"] = finiteOrNull(dof.depth_mm);
    j["near"] = finiteOrNull(dof.near_mm / unit_mm);
    j["far"] = finiteOrNull(dof.far_mm / unit_mm);
    j["coc_at_infinity_mm"] = focus::circleOfConfusion_mm(lens, std::numeric_limits<double>::infinity());
    return j;
}

focus::CommandRegistrar lensCommand{focus::Command{
    "--lens", "", 0, "Set the lens for the commands that follow", kLensModifiers,
    [](focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>&) {
        std::string why;
        if (!applyLensModifiers(m, s.lens, why))
            return s.fail("--lens: " + why);
        s.lensGiven = true;
        for (focus::LensValue v : {focus::LensValue::FocalLength, focus::LensValue::FilmBack, focus::LensValue::FNumber,
                                   focus::LensValue::FocusDistance})
            if (m.has(focus::lensModifierFor(v)))
                s.lensValuesGiven.insert(v);
        s.info("lens: " + lensReport(s.lens).dump());
        return true;
    }}};

focus::CommandRegistrar lensInfoCommand{focus::Command{
    "--lensinfo", "", 0, "Print the lens's hyperfocal distance and depth-of-field limits as one JSON object",
    kLensModifiers, [](focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>&) {
        focus::Lens lens = s.lens;
        std::string why;
        if (!applyLensModifiers(m, lens, why))
            return s.fail("--lensinfo: " + why);
        std::vector<std::string> missing;
        for (focus::LensValue v : {focus::LensValue::FocalLength, focus::LensValue::FNumber,
                                   focus::LensValue::FocusDistance})
            if (!m.has(focus::lensModifierFor(v)) && !s.lensValuesGiven.count(v))
                missing.push_back(focus::describeLensValue(v) + ": give :" + focus::lensModifierFor(v) + "=…");
        if (!missing.empty())
            return s.fail("--lensinfo: the lens has no " + OIIO::Strutil::join(missing, "; no "));
        s.out << lensReport(lens).dump() << "\n";
        return true;
    }}};

}  // namespace
