// Which channels are data, not light. A refocus spreads light; averaging an object id, a normal or a motion
// vector over a circle of confusion gives values no surface has (fractional ids, normals of no length), so such
// channels are carried through from the nearest sample instead. A channel is named "pass.channel" or, in a
// multi-layer file, "layer.pass.channel" (Blender's "ViewLayer.IndexOB.X"); it is data when its pass — any
// component before the last — or its whole name is one of the passes below, or its last component is a depth or
// an id.
#include "focus/defocus.h"

#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <vector>

namespace focus {
namespace {

/// Pass names, lower case, of renderers' data AOVs.
constexpr const char* kDataPasses[] = {
    // depth: Blender Depth, Nuke depth, RenderMan z, Arnold Z; Blender's Mist is a normalised depth
    "depth", "z", "zback", "mist",
    // surface ids: Blender IndexOB / IndexMA, Arnold ID, RenderMan id, Nuke's object/material ids
    "indexob", "indexma", "id", "objectid", "materialid", "object_id", "material_id",
    // normals: Blender Normal, Arnold N, RenderMan Nn / Ns / Ng, Nuke N
    "normal", "normals", "n", "nn", "ns", "ng", "denoising normal",
    // positions: Blender Position, Arnold P / Pref, RenderMan P / Ps / Pref, Nuke P / Pworld
    "position", "p", "pref", "ps", "pw", "pworld", "pos",
    // texture coordinates: Blender UV, RenderMan st, Nuke uv
    "uv", "st",
    // motion: Blender Vector, Arnold motionvector, RenderMan dPdtime / motionBack / motionFore, Nuke forward /
    // backward / motion
    "vector", "motionvector", "motionvectors", "motion", "dpdtime", "motionback", "motionfore", "forward",
    "backward", "velocity",
    // render statistics: RenderMan cpuTime / sampleCount
    "cputime", "samplecount",
};

bool isDataPass(const std::string& component)
{
    const std::string lower = OIIO::Strutil::lower(component);
    return std::any_of(std::begin(kDataPasses), std::end(kDataPasses),
                       [&](const char* pass) { return lower == pass; });
}

/// The last component names an id or a depth: "Z", "ZBack", "id", "object_id", "objectId", "mask.ID".
bool isDataQuantity(const std::string& last)
{
    const std::string lower = OIIO::Strutil::lower(last);
    return lower == "z" || lower == "zback" || lower == "depth" || lower == "id" || OIIO::Strutil::ends_with(lower, "_id")
           || OIIO::Strutil::ends_with(last, "Id") || OIIO::Strutil::ends_with(last, "ID");
}

}  // namespace

bool DataChannels::contains(const std::string& channelName) const
{
    if (listed)
        return std::find(listed->begin(), listed->end(), channelName) != listed->end();
    return isDataChannel(channelName);
}

bool isDataChannel(const std::string& channelName)
{
    const std::vector<std::string> parts = OIIO::Strutil::splits(channelName, ".");
    if (parts.empty())
        return false;
    if (OIIO::Strutil::icontains(channelName, "crypto"))  // cryptomatte: id hashes and their coverage ranks
        return true;
    if (isDataQuantity(parts.back()))
        return true;
    if (parts.size() == 1)
        return isDataPass(parts[0]);
    return std::any_of(parts.begin(), parts.end() - 1, isDataPass);
}

}  // namespace focus
