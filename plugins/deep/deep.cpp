// --deepmerge replaces the two top images, deep passes of one shot, with their merge (as oiiotool's: every
// pixel's samples interleaved by depth, split and merged where they overlap, and culled behind opaque ones).
#include "focus/cli/command.h"

#include <OpenImageIO/imagebufalgo.h>

namespace {

bool runDeepMerge(focus::Session& s, const focus::Modifiers&, const std::vector<std::string>&)
{
    if (!s.top("--deepmerge", 2))
        return false;
    const focus::StackImage b = s.stack.back();
    const focus::StackImage& a = s.stack[s.stack.size() - 2];
    if (!a.buf->deep() || !b.buf->deep())
        return s.fail("--deepmerge: " + (a.buf->deep() ? b.name : a.name) + " is not a deep image");
    auto merged = std::make_shared<OIIO::ImageBuf>();
    if (!OIIO::ImageBufAlgo::deep_merge(*merged, *a.buf, *b.buf, true, {}, s.nthreads))
        return s.fail("--deepmerge: " + merged->geterror());
    const std::string name = "deepmerge(" + a.name + ", " + b.name + ")";
    s.stack.pop_back();
    s.stack.back() = {merged, name};
    return true;
}

bool runFlatten(focus::Session& s, const focus::Modifiers&, const std::vector<std::string>&)
{
    focus::StackImage* top = s.top("--flatten");
    if (!top)
        return false;
    if (!top->buf->deep())
        return s.fail("--flatten: " + top->name + " is not a deep image");
    auto flat = std::make_shared<OIIO::ImageBuf>();
    if (!OIIO::ImageBufAlgo::flatten(*flat, *top->buf, {}, s.nthreads))
        return s.fail("--flatten: " + top->name + ": " + flat->geterror());
    *top = {flat, "flatten(" + top->name + ")"};
    return true;
}

focus::CommandRegistrar deepMergeCommand{focus::Command{
    "--deepmerge", "", 0, "Merge the two top deep images into one (as oiiotool --deepmerge)", {}, runDeepMerge}};

focus::CommandRegistrar flattenCommand{focus::Command{
    "--flatten", "", 0, "Composite the top deep image's samples into a flat image (as oiiotool --flatten)", {},
    runFlatten}};

}  // namespace
