// --depth FILE attaches the depth AOV in FILE to the top image as its Z channel, for renders that write depth
// beside the beauty pass rather than in it.
#include "focus/cli/command.h"
#include "focus/image_io.h"
#include "focus/read.h"

namespace {

bool runDepth(focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>& args)
{
    focus::StackImage* top = s.top("--depth");
    if (!top)
        return false;
    const std::string& path = args.at(0);
    OIIO::ImageBuf depth;
    std::string why;
    if (!focus::readImage(path, depth, &why, 0))
        return s.fail("--depth: " + why);
    auto joined = std::make_shared<OIIO::ImageBuf>();
    if (!focus::attachDepth(*joined, *top->buf, depth, m.get("ch"), s.nthreads))
        return s.fail("--depth: " + path + ": " + joined->geterror());
    top->buf = std::move(joined);
    top->name += " + depth(" + path + ")";
    return true;
}

focus::CommandRegistrar depthCommand{focus::Command{
    "--depth", "FILE", 1, "Attach FILE's depth channel to the top image as Z (windows must match)",
    {{"ch", "the depth channel in FILE (default Z, depth.Z, *.Z, or its only channel)"}}, runDepth}};

}  // namespace
