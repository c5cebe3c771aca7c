// --camera sets, for the commands after it, the camera of an image's header (from=FILE, else the top image) or
// one given explicitly: the pose and film --vdbdeep renders through, and the lens --defocus refocuses with
// (focalLength, the projection worldToNDC · worldToCamera⁻¹ or focus:sensorWidth, aperture, focus,
// focus:sceneUnits). Its modifiers override what the header says or supply what it lacks; the lens ones are
// --lens's and are checked as --lens checks them.
#include "focus/camera.h"
#include "focus/cli/command.h"
#include "focus/image_io.h"
#include "focus/volume_camera.h"

#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>

namespace {

using focus::Modifiers;
using focus::Session;

/// Modifiers that only make sense for a lens: giving one asks --camera to complete the lens or say what is missing.
bool asksForLens(const Modifiers& m)
{
    for (const char* key : {"fstop", "focus", "model", "coc"})
        if (m.has(key))
            return true;
    return false;
}

bool asksForPose(const Modifiers& m)
{
    for (const char* key : {"eye", "target", "up", "res"})
        if (m.has(key))
            return true;
    return false;
}

bool getResolution(const Modifiers& m, int& width, int& height, std::string& why)
{
    if (!m.has("res"))
        return true;
    int w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(m.get("res").c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 1 || h < 1
        || w > focus::kMostImageSide_px || h > focus::kMostImageSide_px) {
        why = "res=" + m.get("res") + " is not WIDTHxHEIGHT in pixels";
        return false;
    }
    width = w;
    height = h;
    return true;
}

/// Why `camera` cannot be looked through; empty when it can (the sizes are checked by the render).
std::string poseProblem(const focus::SceneCamera& camera)
{
    const Imath::V3d view = camera.lookAt - camera.position;
    if (!(view.length() > 0.0))
        return "target= must differ from eye=";
    if (!(view.normalized().cross(camera.up).length() > 1e-9))
        return "up= must not be parallel to the viewing direction";
    return "";
}

/// The header --camera reads: from=FILE's (pixels not read), else the top image's, else none.
bool headerSpec(Session& s, const Modifiers& m, std::optional<OIIO::ImageSpec>& spec, std::string& name)
{
    if (m.has("from")) {
        name = m.get("from");
        OIIO::ImageSpec fromSpec;
        std::string why;
        if (!focus::checkImageFile(name, 0, s.maxMemory_bytes, &why, &fromSpec))  // damaged headers refused first
            return s.fail("--camera: " + why);
        spec = fromSpec;
        return true;
    }
    if (!s.stack.empty()) {
        spec = s.stack.back().buf->spec();
        name = s.stack.back().name;
    }
    return true;
}

/// s.camera ← the header's pose (required with from=, else used when the header has one) under the explicit
/// modifiers. Without a header pose and without explicit pose modifiers the session's camera is left alone.
bool setPose(Session& s, const Modifiers& m, const std::optional<OIIO::ImageSpec>& spec)
{
    focus::VolumeCamera camera;
    std::string why;
    const bool fromHeader = spec && focus::cameraFromSpec(*spec, camera, &why);
    if (m.has("from") && !fromHeader)
        return s.fail("--camera: " + m.get("from") + ": " + why);
    std::string units = focus::lengthUnitName(camera.units);
    if (!m.getChoice("units", {"mm", "cm", "m", "in", "ft"}, units, &why))
        return s.fail("--camera: " + why);
    if (!fromHeader && !asksForPose(m) && spec)
        return true;  // an image without a pose, none given: only its lens is wanted
    camera.units = *focus::parseLengthUnit(units);
    focus::SceneCamera& c = camera.camera;
    if (!m.getNumber("focal", c.focalLength_mm, &why) || !m.getNumber("sensor", c.sensorWidth_mm, &why)
        || !getResolution(m, c.width, c.height, why) || !m.getVector("eye", c.position, &why)
        || !m.getVector("target", c.lookAt, &why) || !m.getVector("up", c.up, &why))
        return s.fail("--camera: " + why);
    if (!(c.focalLength_mm > 0.0) || !(c.sensorWidth_mm > 0.0))
        return s.fail("--camera: focal= and sensor= must be positive (mm)");
    if (const std::string problem = poseProblem(c); !problem.empty())
        return s.fail("--camera: " + problem);
    s.info(OIIO::Strutil::fmt::format("camera at ({:g}, {:g}, {:g}) {}, {:g} mm on {:g} mm film, {}x{}",
                                      c.position.x, c.position.y, c.position.z, focus::lengthUnitName(camera.units),
                                      c.focalLength_mm, c.sensorWidth_mm, c.width, c.height));
    s.camera = camera;
    return true;
}

/// s.lens ← the header's lens under the modifiers (as --lens). When the header and the modifiers together
/// leave a value missing, that is an error only if a lens modifier asked for a lens; otherwise the lens is
/// left for --lens or --defocus's own header rule.
bool setLens(Session& s, const Modifiers& m, const std::optional<OIIO::ImageSpec>& spec, const std::string& name)
{
    focus::Lens lens = s.lens;
    std::vector<std::string> stillMissing;
    const std::vector<focus::LensValue> lacking =
        spec ? focus::applyHeaderCamera(*spec, lens)
             : std::vector<focus::LensValue>{focus::LensValue::FNumber, focus::LensValue::FocusDistance};
    for (focus::LensValue v : lacking)
        if (!m.has(focus::lensModifierFor(v)))
            stillMissing.push_back(focus::describeLensValue(v) + ", give :" + focus::lensModifierFor(v) + "=…");
    if (!stillMissing.empty()) {
        if (!asksForLens(m))
            return true;
        return s.fail("--camera: the header of " + (spec ? name : std::string("(no image)")) + " has no "
                      + OIIO::Strutil::join(stillMissing, "; no "));
    }
    const focus::Command* lensCommand = focus::CommandRegistry::global().find("--lens");
    if (!lensCommand)
        return s.fail("--camera: no --lens command to apply the modifiers");
    // --lens reads only its own modifiers and checks them as it checks its own, but its error is --camera's.
    Session lensSession(s.out, s.err);
    lensSession.lens = lens;
    lensSession.verbosity = s.verbosity;
    if (!lensCommand->run(lensSession, m, {})) {
        const std::string& why = lensSession.error();
        return s.fail("--camera: " + (OIIO::Strutil::starts_with(why, "--lens: ") ? why.substr(8) : why));
    }
    s.lens = lensSession.lens;
    s.lensGiven = lensSession.lensGiven;
    s.lensValuesGiven = lensSession.lensValuesGiven;
    for (focus::LensValue v : {focus::LensValue::FocalLength, focus::LensValue::FilmBack, focus::LensValue::FNumber,
                               focus::LensValue::FocusDistance})
        if (spec && std::find(lacking.begin(), lacking.end(), v) == lacking.end())
            s.lensValuesGiven.insert(v);  // the header gave it
    return true;
}

bool runCamera(Session& s, const Modifiers& m, const std::vector<std::string>&)
{
    std::optional<OIIO::ImageSpec> spec;
    std::string name;
    return headerSpec(s, m, spec, name) && setPose(s, m, spec) && setLens(s, m, spec, name);
}

focus::CommandRegistrar cameraCommand{focus::Command{
    "--camera", "", 0,
    "Set the camera (pose, film, lens) from an image's header (from=, else the top image) or explicitly",
    {{"from", "an image whose OpenEXR camera attributes give it (worldToCamera, worldToNDC, display window)"},
     {"focal", "focal length, mm (default: the header's; without one it must be given)"},
     {"sensor", "film-back width, mm (default: the header's, else 36)"},
     {"res", "WIDTHxHEIGHT in pixels (default: the header's display window, else 512x512)"},
     {"eye", "x,y,z: the camera's position (default: the header's, else 0,0,0)"},
     {"target", "x,y,z: a point it looks at (default 0,0,1)"},
     {"up", "x,y,z: the image's up direction (default 0,1,0)"},
     {"units", "scene units of eye, target, volumes and depth: mm, cm, m (default: the header's, else m), in, ft"},
     {"fstop", "as --lens: aperture number (default: the header's aperture)"},
     {"focus", "as --lens: focus distance, in scene units (default: the header's focus)"},
     {"model", "as --lens: fov or potmesil"},
     {"fit", "as --lens: the image side sensor= spans: horizontal, vertical or auto"},
     {"coc", "as --lens: film-plane circle for the depth-of-field limits, mm"}},
    runCamera}};

}  // namespace
