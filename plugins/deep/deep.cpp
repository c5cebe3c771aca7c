// --deepmerge replaces the two top images, deep passes of one shot, with their merge (as oiiotool's: every
// pixel's samples interleaved by depth, split and merged where they overlap, and culled behind opaque ones). The
// merge keeps its inputs' header (the camera, for a later --defocus) and their channels' file types.
#include "focus/cli/command.h"

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>

namespace {

/// The channels of `a` that `b` lacks, comma-separated.
std::string missingFrom(const OIIO::ImageSpec& a, const OIIO::ImageSpec& b)
{
    std::vector<std::string> missing;
    for (const std::string& name : a.channelnames)
        if (b.channelindex(name) < 0)
            missing.push_back(name);
    return OIIO::Strutil::join(missing, ", ");
}

/// The passes share their camera: what `a`'s header says, then what only `b`'s adds.
void keepHeaders(OIIO::ImageSpec& merged, const OIIO::ImageSpec& a, const OIIO::ImageSpec& b)
{
    for (const OIIO::ImageSpec* from : {&a, &b})
        for (const OIIO::ParamValue& attr : from->extra_attribs)
            if (!merged.find_attribute(attr.name()))
                merged.extra_attribs.push_back(attr);
}

bool runDeepMerge(focus::Session& s, const focus::Modifiers&, const std::vector<std::string>&)
{
    if (!s.top("--deepmerge", 2))
        return false;
    const focus::StackImage b = s.stack.back();
    const focus::StackImage& a = s.stack[s.stack.size() - 2];
    if (!a.buf->deep() || !b.buf->deep())
        return s.fail("--deepmerge: " + (a.buf->deep() ? b.name : a.name) + " is not a deep image");
    const OIIO::ImageSpec &specA = a.buf->spec(), &specB = b.buf->spec();
    if (specA.channelnames != specB.channelnames) {
        const std::string onlyA = missingFrom(specA, specB), onlyB = missingFrom(specB, specA);
        return s.fail("--deepmerge: " + a.name + " and " + b.name + " have different channels ("
                      + OIIO::Strutil::join(specA.channelnames, ",") + " against "
                      + OIIO::Strutil::join(specB.channelnames, ",") + (onlyA.empty() ? "" : "; only in the first: " + onlyA)
                      + (onlyB.empty() ? "" : "; only in the second: " + onlyB) + ")");
    }
    auto merged = std::make_shared<OIIO::ImageBuf>();
    if (!OIIO::ImageBufAlgo::deep_merge(*merged, *a.buf, *b.buf, true, {}, s.nthreads))
        return s.fail("--deepmerge: " + merged->geterror());
    keepHeaders(merged->specmod(), specA, specB);
    focus::ChannelTypes types = a.fileTypes;
    types.insert(b.fileTypes.begin(), b.fileTypes.end());
    const std::string name = "deepmerge(" + a.name + ", " + b.name + ")";
    s.stack.pop_back();
    s.stack.back() = {merged, name, types};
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
    *top = {flat, "flatten(" + top->name + ")", top->fileTypes};
    return true;
}

focus::CommandRegistrar deepMergeCommand{focus::Command{
    "--deepmerge", "", 0, "Merge the two top deep images into one (as oiiotool --deepmerge)", {}, runDeepMerge}};

focus::CommandRegistrar flattenCommand{focus::Command{
    "--flatten", "", 0, "Composite the top deep image's samples into a flat image (as oiiotool --flatten)", {},
    runFlatten}};

}  // namespace
