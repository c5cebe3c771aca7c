#include "focus/depth.h"

#include <OpenImageIO/imagebufalgo_util.h>
#include <OpenImageIO/strutil.h>

#include <cmath>
#include <limits>

namespace focus {

std::optional<DepthMode> parseDepthMode(const std::string& name)
{
    if (name == "z") return DepthMode::Planar;
    if (name == "radial") return DepthMode::Radial;
    if (name == "inverse") return DepthMode::Inverse;
    if (name == "normalized") return DepthMode::Normalized;
    return std::nullopt;
}

std::string validateDepthInterpretation(const DepthInterpretation& depth)
{
    if (depth.mode != DepthMode::Normalized)
        return "";
    if (!std::isfinite(depth.near) || !std::isfinite(depth.far) || !(depth.near >= 0.0) || !(depth.far > depth.near))
        return OIIO::Strutil::fmt::format("depthmode=normalized needs 0 <= near < far (got near={}, far={})",
                                          depth.near, depth.far);
    return "";
}

DepthDecoder::DepthDecoder(const DepthInterpretation& depth, const Lens& lens, const OIIO::ImageSpec& spec)
    : depth_(depth)
{
    if (depth.units)
        toLensUnits_ = millimetresPer(*depth.units) / millimetresPer(lens.sceneUnits);
    focal_px_ = lens.focalLength_mm * spec.full_width / lens.sensorWidth_mm;
    pixelAspect_ = spec.get_float_attribute("PixelAspectRatio", 1.0f);
    if (!(pixelAspect_ > 0.0))
        pixelAspect_ = 1.0;
    centreX_ = spec.full_x + 0.5 * spec.full_width;
    centreY_ = spec.full_y + 0.5 * spec.full_height;
}

double DepthDecoder::planar(double stored, int x, int y, double alpha) const
{
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    double v = stored;
    if (depth_.premultiplied)
        v = alpha > 0.0 ? v / alpha : kNaN;  // no coverage: no depth to recover
    switch (depth_.mode) {
    case DepthMode::Planar: break;
    case DepthMode::Inverse: v = v > 0.0 ? 1.0 / v : v == 0.0 ? std::numeric_limits<double>::infinity() : kNaN; break;
    case DepthMode::Normalized: v = depth_.near + v * (depth_.far - depth_.near); break;
    case DepthMode::Radial: {
        // The pixel centre's ray, on the plane one focal length away: its length there over the focal length
        // is 1/cos of its angle to the axis, and planar = radial · cos.
        const double u = (x + 0.5 - centreX_) / focal_px_;
        const double w = (y + 0.5 - centreY_) / (focal_px_ * pixelAspect_);
        v /= std::sqrt(1.0 + u * u + w * w);
        break;
    }
    }
    return v * toLensUnits_;
}

bool convertDepth(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, int depthChannel, const DepthInterpretation& depth,
                  const Lens& lens, OIIO::ROI roi, int nthreads)
{
    if (src.deep()) {
        dst.errorfmt("convertDepth: the input is deep; its samples are converted by toDeepSamples");
        return false;
    }
    if (depthChannel < 0 || depthChannel >= src.nchannels()) {
        dst.errorfmt("convertDepth: no depth channel {}", depthChannel);
        return false;
    }
    if (const std::string why = validateDepthInterpretation(depth); !why.empty()) {
        dst.errorfmt("{}", why);
        return false;
    }
    const int alphaChannel = src.spec().alpha_channel >= 0 ? src.spec().alpha_channel : src.spec().channelindex("A");
    if (depth.premultiplied && alphaChannel < 0) {
        dst.errorfmt("premultiplied depth needs an alpha channel (A) to divide by");
        return false;
    }
    OIIO::ImageSpec spec = src.spec();
    spec.set_format(OIIO::TypeFloat);
    if (!OIIO::ImageBufAlgo::IBAprep(roi, &dst, &src, nullptr, &spec))
        return false;
    const DepthDecoder decoder(depth, lens, src.spec());
    OIIO::ImageBufAlgo::parallel_image(roi, OIIO::paropt(nthreads), [&](OIIO::ROI part) {
        OIIO::ImageBuf::ConstIterator<float> in(src, part);
        for (OIIO::ImageBuf::Iterator<float> out(dst, part); !out.done(); ++out, ++in) {
            for (int c = part.chbegin; c < part.chend; ++c)
                out[c] = in[c];
            const double alpha = alphaChannel >= 0 ? in[alphaChannel] : 1.0;
            out[depthChannel] = float(decoder.planar(in[depthChannel], out.x(), out.y(), alpha));
        }
    });
    return true;
}

}  // namespace focus
