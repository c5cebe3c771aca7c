// The render layers of a flat multi-layer image (Blender's view layers, "ViewLayer.Pass.channel"; Nuke's and
// other renderers' "layer.channel"): each layer with a depth pass of its own is refocused by that depth alone.
// Blurring one layer by another's depth gives circles of confusion of the wrong size with no sign of it, so a
// channel whose layer cannot be told refuses the refocus instead.
#pragma once
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

namespace focus::detail {

struct ChannelLayer {
    std::string name;           ///< "" for the channels without a layer prefix
    std::vector<int> channels;  ///< the layer's channels in the image's order, its depth among them
    int depthChannel = -1;
};

/// The layers of `spec` that hold a depth channel, in the order of their depths: a depth channel's last component
/// is Z, and it belongs to the layer its name names before that — "main.Depth.Z" and "main.Z" to "main"; "Z",
/// "depth.Z" and "Depth.Z" to the un-prefixed one. A channel belongs to the layer whose name (and a dot) begins
/// it, else to the un-prefixed layer. `orphans` ← the channels that belong to no layer with a depth (the
/// un-prefixed ones, when that layer has none).
std::vector<ChannelLayer> channelLayers(const OIIO::ImageSpec& spec, std::vector<int>* orphans);

}  // namespace focus::detail
