// Which channels hold data rather than light. Every refocus carries data through unchanged — each output pixel
// takes the value of its nearest input sample, never an average — and spreads only light.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace focus {

/// True for channels that hold data rather than light: depth, ids, cryptomatte, normals, positions, UVs, motion
/// vectors and the like, by the pass names of Blender, Arnold, RenderMan and Nuke. The table is in
/// src/samples/data_channels.cpp; docs/commands.md lists it.
bool isDataChannel(const std::string& channelName);

/// The rule a refocus applies: the isDataChannel() table, or, when `listed` is set (--defocus:data=LIST),
/// exactly the channels it names. A flat image's depth channel is data whatever the rule says.
struct DataChannels {
    std::optional<std::vector<std::string>> listed;

    bool contains(const std::string& channelName) const;
};

}  // namespace focus
