#include "refocus/deep_ray_march.h"

#include <OpenImageIO/deepdata.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/sampling.h"
#include "util/roi_index.h"

namespace focus::detail {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
/// Transmittance below which a ray counts as stopped (opacity ~1).
constexpr double kOpaque = 1e-6;

double inverse(double z) { return std::isinf(z) ? 0.0 : 1.0 / z; }

/// Clips the segment q0 + t·dq, t ∈ [t0, t1], to [lo, hi) along one axis; false when nothing is left.
bool clipAxis(double q0, double dq, double lo, double hi, double& t0, double& t1)
{
    if (dq == 0.0)
        return q0 >= lo && q0 < hi;
    double ta = (lo - q0) / dq, tb = (hi - q0) / dq;
    if (ta > tb)
        std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    return t0 <= t1;
}

}  // namespace

DeepRayMarcher::DeepRayMarcher(const OIIO::ImageBuf& samples, const Lens& lens, double tolerance)
    : data_(samples.roi())
{
    const OIIO::ImageSpec& spec = samples.spec();
    const int zChannel = spec.channelindex("Z"), zBackChannel = spec.channelindex("ZBack");
    for (int c = 0; c < spec.nchannels; ++c)
        if (c != zChannel && c != zBackChannel) {
            if (c == spec.alpha_channel)
                alpha_ = int(channels_.size());
            channels_.push_back(c);
        }
    // r(w) = r∞·(1 − w/w_focus): the signed CoC radius at infinity, and the focus plane's inverse depth.
    radiusAtInfinity_px_ = 0.5 * signedCircleOfConfusion_px(lens, kInfinity, spec.full_width);
    wFocus_ = sceneToMillimetres(lens, 1.0) / lens.focusDistance_mm;

    const OIIO::DeepData& deep = *samples.deepdata();
    const int64_t pixels = int64_t(data_.width()) * data_.height();
    first_.reserve(size_t(pixels) + 1);
    wNear_ = 0.0, wFar_ = kInfinity;
    for (int64_t p = 0; p < pixels; ++p) {
        first_.push_back(uint32_t(samples_.size()));
        for (int s = 0; s < deep.samples(p); ++s) {
            Sample sample;
            sample.z = deep.deep_value(p, zChannel, s);
            sample.zBack = deep.deep_value(p, zBackChannel, s);
            sample.alpha = alpha_ >= 0 ? deep.deep_value(p, spec.alpha_channel, s) : 1.0f;
            const bool volume = sample.zBack > sample.z;
            sample.wNear = float(inverse(sample.z) * (volume ? 1.0 : 1.0 + tolerance));
            sample.wFar = float(inverse(sample.zBack) * (volume ? 1.0 : 1.0 - tolerance));
            wNear_ = std::max(wNear_, double(sample.wNear));
            wFar_ = std::min(wFar_, double(sample.wFar));
            samples_.push_back(sample);
            for (int c : channels_)
                values_.push_back(deep.deep_value(p, c, s));
        }
    }
    first_.push_back(uint32_t(samples_.size()));
}

bool DeepRayMarcher::visit(int x, int y, double wNear, double wFar, double& T, double* sum) const
{
    const size_t pixel = pixelIndex(data_, x, y);
    const size_t nch = channels_.size();
    for (uint32_t s = first_[pixel]; s < first_[pixel + 1]; ++s) {
        const Sample& sample = samples_[s];
        if (sample.wNear < wFar || sample.wFar > wNear)
            continue;  // the ray is in front of it or past it in this pixel
        double share = 1.0;
        if (sample.zBack > sample.z && std::isfinite(sample.zBack)) {
            // A volume sample by the length crossed (OpenEXR: alpha inside follows 1 − (1 − α)^share).
            const double zA = wNear > 0.0 ? 1.0 / wNear : kInfinity, zB = wFar > 0.0 ? 1.0 / wFar : kInfinity;
            const double crossed = std::min(double(sample.zBack), zB) - std::max(double(sample.z), zA);
            share = std::clamp(crossed / (double(sample.zBack) - sample.z), 0.0, 1.0);
            if (share <= 0.0)
                continue;
        }
        const double a = sample.alpha;
        const double partial = share < 1.0 ? 1.0 - std::pow(std::max(0.0, 1.0 - a), share) : a;
        const double scale = share < 1.0 ? (a > 0.0 ? partial / a : share) : 1.0;
        const float* v = &values_[size_t(s) * nch];
        for (size_t c = 0; c < nch; ++c)
            sum[c] += T * scale * v[c];
        T *= 1.0 - std::min(1.0, partial);
        if (T < kOpaque)
            return false;
    }
    return true;
}

void DeepRayMarcher::trace(const Imath::V2d& film, const Imath::V2d& onLens, double* sum) const
{
    if (!samples_.empty()) {
        // The segment from the nearest sample's inverse depth (t = 0) to the farthest's (t = 1).
        const Imath::V2d d = onLens * radiusAtInfinity_px_;
        const Imath::V2d q0 = film + d * (1.0 - wNear_ / wFocus_);
        const Imath::V2d dq = d * ((wNear_ - wFar_) / wFocus_);
        double t0 = 0.0, t1 = 1.0;
        if (clipAxis(q0.x, dq.x, data_.xbegin, data_.xend, t0, t1)
            && clipAxis(q0.y, dq.y, data_.ybegin, data_.yend, t0, t1)) {
            const Imath::V2d start = q0 + dq * t0;
            int ix = std::clamp(int(std::floor(start.x)), data_.xbegin, data_.xend - 1);
            int iy = std::clamp(int(std::floor(start.y)), data_.ybegin, data_.yend - 1);
            const int stepX = dq.x > 0.0 ? 1 : -1, stepY = dq.y > 0.0 ? 1 : -1;
            const double deltaX = dq.x != 0.0 ? 1.0 / std::abs(dq.x) : kInfinity;
            const double deltaY = dq.y != 0.0 ? 1.0 / std::abs(dq.y) : kInfinity;
            double nextX = dq.x != 0.0 ? (ix + (stepX > 0 ? 1 : 0) - q0.x) / dq.x : kInfinity;
            double nextY = dq.y != 0.0 ? (iy + (stepY > 0 ? 1 : 0) - q0.y) / dq.y : kInfinity;
            double T = 1.0, tEnter = t0;
            auto w = [&](double t) { return wNear_ + t * (wFar_ - wNear_); };
            while (true) {
                const double tExit = std::min({nextX, nextY, t1});
                if (!visit(ix, iy, w(tEnter), w(tExit), T, sum) || tExit >= t1)
                    break;
                if (nextX < nextY)
                    ix += stepX, nextX += deltaX;
                else
                    iy += stepY, nextY += deltaY;
                if (ix < data_.xbegin || ix >= data_.xend || iy < data_.ybegin || iy >= data_.yend)
                    break;
                tEnter = tExit;
            }
        }
    }
}

double DeepRayMarcher::tracePixel(int x, int y, int rays, uint32_t seed, uint32_t stream, double* mean) const
{
    const uint32_t filmPattern = hashPixel(x, y, seed, stream), lensPattern = hashPixel(x, y, seed, stream + 1);
    const size_t nch = channels_.size();
    std::vector<double> ray(nch), squares(nch, 0.0);
    std::fill(mean, mean + nch, 0.0);
    for (int s = 0; s < rays; ++s) {
        std::fill(ray.begin(), ray.end(), 0.0);
        trace(Imath::V2d(x, y) + correlatedMultiJitter(s, rays, filmPattern),
              concentricDisc(correlatedMultiJitter(s, rays, lensPattern)), ray.data());
        for (size_t c = 0; c < nch; ++c)
            mean[c] += ray[c], squares[c] += ray[c] * ray[c];
    }
    double variance = 0.0;
    int colours = 0;
    for (size_t c = 0; c < nch; ++c) {
        mean[c] /= rays;
        if (int(c) != alpha_)
            variance += std::max(0.0, squares[c] / rays - mean[c] * mean[c]), ++colours;
    }
    return colours > 0 ? variance / colours : 0.0;
}

}  // namespace focus::detail
