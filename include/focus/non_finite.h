// Samples whose colour holds NaN or infinity. Spread by a point-spread function, one such sample turns every
// output pixel it reaches into NaN, so --defocus finds them first, drops them or clamps their values, and counts
// them in a warning.
#pragma once
#include <optional>
#include <string>

#include <OpenImageIO/imagebuf.h>

#include "focus/data_channels.h"

namespace focus {

enum class NonFinitePolicy {
    Drop,   ///< the sample's depth becomes NaN: defocus() spreads nothing of it, as of any sample without depth
    Clamp,  ///< NaN becomes 0, +Inf (−Inf) the channel's largest (smallest) finite value in the image
};

/// "drop", "clamp"; nullopt otherwise.
std::optional<NonFinitePolicy> parseNonFinitePolicy(const std::string& name);

/// Finds the samples (flat: pixels) of `src` with a NaN or infinite value in a channel defocus() spreads: all
/// but depth — channel `depthChannel` of a flat image, Z and ZBack of a deep one — and the `data` ones. Returns how many; when there are any, dst ← src (flat: in float) with them handled by `policy`, else
/// dst is left as it was. A flat src without a depth channel (depthChannel < 0) is left for defocus() to
/// refuse: 0. The survey runs on nthreads threads (0: all).
long long fixNonFinite(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, int depthChannel, NonFinitePolicy policy,
                       int nthreads = 0, const DataChannels& data = {});

}  // namespace focus
