// Colour commands: which OCIO config to use, what the next input and output are encoded in, and an explicit
// conversion of the top image, as in oiiotool.
#include "focus/cli/command.h"

namespace {

/// The canonical name of a colour space the session's config knows; false after failing with `command`.
bool resolveColorSpace(focus::Session& s, const std::string& command, const std::string& name,
                       std::string& canonical)
{
    const focus::ColorConfig* config = s.colorConfig();
    if (!config)
        return false;
    canonical = config->resolve(name);
    if (canonical.empty())
        return s.fail(command + ": unknown colour space '" + name + "' in '" + config->path() + "'");
    return true;
}

bool runColorConfig(focus::Session& s, const focus::Modifiers&, const std::vector<std::string>& args)
{
    std::string error;
    std::shared_ptr<const focus::ColorConfig> config = focus::ColorConfig::load(args[0], &error);
    if (!config)
        return s.fail("--colorconfig: " + error);
    s.colorConfigPath = args[0];
    s.color = config;
    s.info("colour config " + config->path());
    return true;
}

bool runIsColorSpace(focus::Session& s, const focus::Modifiers&, const std::vector<std::string>& args)
{
    return resolveColorSpace(s, "--iscolorspace", args[0], s.inputColorSpace);
}

bool runToColorSpace(focus::Session& s, const focus::Modifiers&, const std::vector<std::string>& args)
{
    return resolveColorSpace(s, "--tocolorspace", args[0], s.outputColorSpace);
}

bool runColorConvert(focus::Session& s, const focus::Modifiers&, const std::vector<std::string>& args)
{
    focus::StackImage* top = s.top("--colorconvert");
    const focus::ColorConfig* config = top ? s.colorConfig() : nullptr;
    if (!config)
        return false;
    if (!config->convert(*top->buf, *top->buf, args[0], args[1], {}, s.nthreads))
        return s.fail("--colorconvert: " + top->buf->geterror());
    s.info("converted " + top->name + " from " + args[0] + " to " + args[1]);
    return true;
}

static focus::CommandRegistrar colorConfigCommand{focus::Command{
    "--colorconfig", "FILE", 1, "use the OCIO config FILE (default: $OCIO, else the shipped configs/focus.ocio)",
    {}, runColorConfig}};
static focus::CommandRegistrar isColorSpaceCommand{focus::Command{
    "--iscolorspace", "NAME", 1, "the next input is encoded in colour space NAME (default: from the file)", {},
    runIsColorSpace}};
static focus::CommandRegistrar toColorSpaceCommand{focus::Command{
    "--tocolorspace", "NAME", 1, "write the next output in colour space NAME (default: from the format)", {},
    runToColorSpace}};
static focus::CommandRegistrar colorConvertCommand{focus::Command{
    "--colorconvert", "FROM TO", 2, "convert the top image's colour from FROM to TO (alpha and data unchanged)",
    {}, runColorConvert}};

}  // namespace
