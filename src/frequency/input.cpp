#include "frequency/input.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/parallel.h"

namespace focus::detail {

namespace {

/// The colour channels of a tidy deep image: all but A, Z and ZBack.
std::vector<int> colourChannels(const OIIO::ImageSpec& spec)
{
    std::vector<int> channels;
    for (int c = 0; c < spec.nchannels; ++c) {
        const std::string& name = spec.channelnames[size_t(c)];
        if (name != "A" && name != "Z" && name != "ZBack")
            channels.push_back(c);
    }
    return channels;
}

}  // namespace

bool readVisibleSurfaces(const OIIO::ImageBuf& src, const Lens& lens, const SampleOptions& options,
                         VisibleSurfaces& surfaces, std::string* error, int nthreads)
{
    OIIO::ImageBuf samples;
    if (!toDeepSamples(samples, src, lens, options, nullptr, {}, nthreads)) {
        *error = samples.geterror();
        return false;
    }
    const OIIO::ImageSpec& spec = samples.spec();
    const OIIO::DeepData& deep = *samples.deepdata();
    const std::vector<int> colour = colourChannels(spec);
    const int alpha = spec.channelindex("A"), z = spec.channelindex("Z");
    const int width = spec.width, height = spec.height;
    surfaces.colour = {width, height, int(colour.size()), std::vector<float>(size_t(width) * height * colour.size())};
    surfaces.depth.assign(size_t(width) * height, std::numeric_limits<double>::infinity());
    surfaces.coc_px.assign(size_t(width) * height, 0.0);
    OIIO::parallel_for(int64_t(0), int64_t(width) * height, [&](int64_t pixel) {
        double transmittance = 1.0;
        for (int s = 0; s < deep.samples(pixel); ++s) {
            const double a = deep.deep_value(pixel, alpha, s);
            for (size_t c = 0; c < colour.size(); ++c)
                surfaces.colour.values[size_t(pixel) * colour.size() + c] +=
                    float(transmittance * deep.deep_value(pixel, colour[c], s));
            const bool crossesHalf = transmittance > 0.5 && transmittance * (1.0 - a) <= 0.5;
            if (crossesHalf)
                surfaces.depth[size_t(pixel)] = deep.deep_value(pixel, z, s);
            transmittance *= 1.0 - a;
        }
        surfaces.coc_px[size_t(pixel)] = signedCircleOfConfusion_px(
            lens, sceneToMillimetres(lens, surfaces.depth[size_t(pixel)]), spec.full_width);
    }, parallelItems(nthreads));
    return true;
}

}  // namespace focus::detail
