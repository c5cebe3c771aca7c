// --samplescene pushes the bundled procedural RGBA+Z scene (the input of the README's main command).
#include "focus/cli/command.h"
#include "focus/cli/sample_scene.h"

namespace {

/// Colour samples per pixel along each axis: beyond it the picture no longer changes, only the time it takes.
constexpr int kMostSupersample = 16;

bool pushSampleScene(focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>&)
{
    focus::SampleSceneOptions opt;
    opt.maxMemory_bytes = s.maxMemory_bytes;
    std::string why;
    if (!m.getInt("width", opt.width, 1, focus::kMostImageSide_px, &why)
        || !m.getInt("height", opt.height, 1, focus::kMostImageSide_px, &why)
        || !m.getInt("supersample", opt.supersample, 1, kMostSupersample, &why)
        || !m.getNumber("focal", opt.focalLength_mm, &why)
        || !m.getNumber("sensor", opt.sensorWidth_mm, &why))
        return s.fail("--samplescene: " + why);
    auto buf = std::make_shared<OIIO::ImageBuf>();
    if (!focus::renderSampleScene(*buf, opt, s.nthreads))
        return s.fail("--samplescene: " + buf->geterror());
    s.stack.push_back({buf, "samplescene", {}});
    return true;
}

focus::CommandRegistrar sampleSceneCommand{focus::Command{
    "--samplescene", "", 0, "Push the bundled procedural RGBA+Z+id scene (spheres, floor, wall lights; depth in m)",
    {{"width", "pixels (default 960)"},
     {"height", "pixels (default 540)"},
     {"supersample", "colour samples per pixel along each axis, 1–16 (default 2; width × height × supersample² at "
                     "most 2^30)"},
     {"focal", "pinhole focal length, mm (default 35)"},
     {"sensor", "film-back width, mm (default 36)"}},
    pushSampleScene}};

}  // namespace
