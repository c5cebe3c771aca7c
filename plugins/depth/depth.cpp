// --depth FILE attaches the depth AOV in FILE to the top image as its Z channel, for renders that write depth
// beside the beauty pass rather than in it. The channel is --depth:ch=NAME FILE, or FILE:ch=NAME as oiiotool
// names a file's channels.
#include "focus/cli/command.h"
#include "focus/image_io.h"
#include "focus/read.h"

#include <OpenImageIO/filesystem.h>

namespace {

/// path and channel of "FILE:ch=NAME" when FILE is no file of that whole name; else `argument` and "".
std::pair<std::string, std::string> fileAndChannel(const std::string& argument)
{
    const size_t at = argument.rfind(":ch=");
    if (at == std::string::npos || OIIO::Filesystem::exists(argument))
        return {argument, ""};
    return {argument.substr(0, at), argument.substr(at + 4)};
}

bool runDepth(focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>& args)
{
    focus::StackImage* top = s.top("--depth");
    if (!top)
        return false;
    const auto [path, suffixChannel] = fileAndChannel(args.at(0));
    if (!suffixChannel.empty() && m.has("ch") && m.get("ch") != suffixChannel)
        return s.fail("--depth: two depth channels given (:ch=" + m.get("ch") + " and " + args.at(0) + ")");
    const std::string channel = suffixChannel.empty() ? m.get("ch") : suffixChannel;
    OIIO::ImageBuf depth;
    std::string why;
    if (!focus::readImage(path, depth, &why, 0))
        return s.fail("--depth: " + why);
    auto joined = std::make_shared<OIIO::ImageBuf>();
    if (!focus::attachDepth(*joined, *top->buf, depth, channel, s.nthreads))
        return s.fail("--depth: " + path + ": " + joined->geterror());
    // -o keeps the depth in the type its own file stored it in.
    const int source = focus::findDepthAovChannel(depth.spec(), channel, nullptr);
    if (source >= 0)
        top->fileTypes["Z"] = depth.nativespec().channelformat(source);
    top->buf = std::move(joined);
    top->name += " + depth(" + path + ")";
    return true;
}

focus::CommandRegistrar depthCommand{focus::Command{
    "--depth", "FILE", 1, "Attach FILE's depth channel (FILE:ch=NAME or :ch=) to the top image as Z (windows must match)",
    {{"ch", "the depth channel in FILE (default Z, depth.Z, *.Z, or its only channel)"}}, runDepth}};

}  // namespace
