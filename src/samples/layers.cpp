#include "samples/layers.h"

#include <OpenImageIO/strutil.h>

#include <algorithm>

namespace focus::detail {
namespace {

/// The layer a depth channel belongs to, or nullptr-like false when `name` is no depth channel.
bool depthLayerOf(const std::string& name, std::string& layer)
{
    std::vector<std::string> parts = OIIO::Strutil::splits(name, ".");
    if (parts.empty() || parts.back() != "Z")
        return false;
    parts.pop_back();
    if (!parts.empty() && OIIO::Strutil::iequals(parts.back(), "depth"))
        parts.pop_back();
    layer = OIIO::Strutil::join(parts, ".");
    return true;
}

bool inLayer(const std::string& channel, const std::string& layer)
{
    return !layer.empty() && OIIO::Strutil::starts_with(channel, layer + ".");
}

}  // namespace

std::vector<ChannelLayer> channelLayers(const OIIO::ImageSpec& spec, std::vector<int>* orphans)
{
    std::vector<ChannelLayer> layers;
    for (int c = 0; c < spec.nchannels; ++c) {
        std::string layer;
        const bool known = std::any_of(layers.begin(), layers.end(), [&](const ChannelLayer& l) {
            return depthLayerOf(spec.channel_name(c), layer) && l.name == layer;
        });
        if (depthLayerOf(spec.channel_name(c), layer) && !known)
            layers.push_back({layer, {}, c});
    }
    if (orphans)
        orphans->clear();
    for (int c = 0; c < spec.nchannels; ++c) {
        // The longest layer name that begins the channel's (a layer may be nested in another's name).
        ChannelLayer* owner = nullptr;
        for (ChannelLayer& l : layers)
            if (inLayer(spec.channel_name(c), l.name) && (!owner || l.name.size() > owner->name.size()))
                owner = &l;
        if (!owner)
            for (ChannelLayer& l : layers)
                if (l.name.empty())
                    owner = &l;
        if (owner)
            owner->channels.push_back(c);
        else if (orphans)
            orphans->push_back(c);
    }
    return layers;
}

}  // namespace focus::detail
