// --scene loads a scene description for the --render commands after it; --render draws it (pinhole, deep or
// through the --lens thin lens) and pushes the image.
#include "focus/cli/command.h"
#include "focus/render.h"
#include "focus/scene.h"

#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <limits>
#include <memory>

namespace {

using focus::Modifiers;
using focus::Session;
using Args = std::vector<std::string>;

bool loadSceneFile(Session& s, const Modifiers&, const Args& args)
{
    auto scene = std::make_shared<focus::Scene>();
    std::string why;
    if (!focus::loadScene(args.at(0), *scene, &why))
        return s.fail("--scene: " + why);
    s.info(OIIO::Strutil::fmt::format("scene {}: {} shapes, {} lights, units {}", args.at(0), scene->shapes.size(),
                                      scene->lights.size(), focus::lengthUnitName(scene->units)));
    s.scene = std::move(scene);
    return true;
}

/// Modifiers that only some modes take, and which.
bool checkModeModifiers(Session& s, const Modifiers& m, const std::string& mode)
{
    const std::pair<const char*, std::vector<std::string>> onlyFor[] = {
        {"supersample", {"pinhole", "deep"}}, {"hits", {"deep"}}, {"spp", {"thinlens"}}};
    for (const auto& [key, modes] : onlyFor)
        if (m.has(key) && std::find(modes.begin(), modes.end(), mode) == modes.end())
            return s.fail(std::string("--render: ") + key + "= applies to mode=" + OIIO::Strutil::join(modes, "|")
                          + ", not " + mode);
    return true;
}

bool readCommonOptions(const Modifiers& m, int& width, int& height, uint32_t& seed, std::string& why)
{
    int seedValue = 0;
    if (!m.getInt("width", width, 1, focus::kMostImageSide_px, &why)
        || !m.getInt("height", height, 1, focus::kMostImageSide_px, &why)
        || !m.getInt("seed", seedValue, 0, std::numeric_limits<int>::max(), &why))
        return false;
    seed = uint32_t(seedValue);
    return true;
}

/// Reads the mode's modifiers and renders. False with `why` set when a modifier is wrong, with `why` empty
/// when the render failed (its error is on `image`).
bool renderMode(Session& s, const Modifiers& m, const focus::Scene& scene, const std::string& mode,
                OIIO::ImageBuf& image, focus::RenderStats& stats, std::string& why)
{
    if (mode == "thinlens") {
        if (!s.lensGiven) {
            why = "mode=thinlens needs a --lens before it (f-number and focus; focal length and film back as "
                  "the scene camera's)";
            return false;
        }
        focus::ThinLensOptions opt;
        opt.stats = &stats;
        opt.maxMemory_bytes = s.maxMemory_bytes;
        opt.progress = s.progress("render");
        if (!readCommonOptions(m, opt.width, opt.height, opt.seed, why) || !m.getInt("spp", opt.samplesPerPixel, &why))
            return false;
        return focus::renderThinLens(image, scene, s.lens, opt, {}, s.nthreads);
    }
    focus::DeepOptions opt;
    opt.stats = &stats;
    opt.maxMemory_bytes = s.maxMemory_bytes;
    opt.progress = s.progress("render");
    if (!readCommonOptions(m, opt.width, opt.height, opt.seed, why) || !m.getInt("supersample", opt.supersample, &why))
        return false;
    if (mode == "pinhole")
        return focus::renderPinhole(image, scene, opt, {}, s.nthreads);
    std::string hits = "visible";
    if (!m.getChoice("hits", {"visible", "all"}, hits, &why))
        return false;
    opt.hits = hits == "all" ? focus::DeepHits::All : focus::DeepHits::Visible;
    return focus::renderDeep(image, scene, opt, {}, s.nthreads);
}

bool renderScene(Session& s, const Modifiers& m, const Args&)
{
    const std::shared_ptr<const focus::Scene> scene = s.scene;
    if (!scene)
        return s.fail("--render needs a --scene FILE before it");
    std::string mode = "pinhole";
    std::string why;
    if (!m.getChoice("mode", {"pinhole", "deep", "thinlens"}, mode, &why))
        return s.fail("--render: " + why);
    if (!checkModeModifiers(s, m, mode))
        return false;
    auto image = std::make_shared<OIIO::ImageBuf>();
    focus::RenderStats stats;
    if (!renderMode(s, m, *scene, mode, *image, stats, why)) {
        const std::string problem = why.empty() ? image->geterror() : why;
        return s.fail("--render: " + scene->source + ": " + OIIO::Strutil::replace(problem, "\n", " ", true));
    }
    const long long rays = stats.cameraRays + stats.shadowRays;
    s.info(OIIO::Strutil::fmt::format("rendered {} {} ({}x{}): {} camera + {} shadow rays in {:.2f} s, {:.3g} rays/s",
                                      scene->source, mode, image->spec().width, image->spec().height,
                                      stats.cameraRays, stats.shadowRays, stats.seconds,
                                      stats.seconds > 0 ? rays / stats.seconds : 0.0));
    s.stack.push_back({image, scene->source + " (" + mode + ")", {}});
    return true;
}

focus::CommandRegistrar sceneCommand{focus::Command{
    "--scene", "FILE", 1, "Load a scene description (JSON) for the --render commands that follow", {},
    loadSceneFile}};

focus::CommandRegistrar renderCommand{focus::Command{
    "--render", "", 0, "Render the --scene and push the image (pinhole RGBA+Z+id, deep, or thin-lens RGBA)",
    {{"mode", "pinhole (default), deep, or thinlens (through the --lens; the ground truth of a refocus)"},
     {"width", "pixels (default: the scene camera's; the field of view is kept)"},
     {"height", "pixels (default: the scene camera's)"},
     {"supersample", "pinhole, deep: n×n jittered rays per pixel (default 1: the pixel centre)"},
     {"hits", "deep: visible (default; rays stop once opaque) or all (every shape, hidden ones too)"},
     {"spp", "thinlens: rays per pixel over film pixel and lens (default 64)"},
     {"seed", "the sample patterns' seed (default 0); renders are deterministic"}},
    renderScene, /*wholeFrame=*/true}};

}  // namespace
