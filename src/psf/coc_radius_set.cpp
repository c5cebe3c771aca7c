#include "focus/coc_radius_set.h"

#include <algorithm>
#include <cmath>

namespace focus {

CocRadiusSet::CocRadiusSet(double maxRadius_px)
    : lastBin_(size_t(std::max(0.0, maxRadius_px) / kBinWidth_px)), words_(lastBin_ / 64 + 1, 0)
{
}

size_t CocRadiusSet::bin(double radius_px) const
{
    const double at = std::abs(radius_px) / kBinWidth_px;
    return at >= double(lastBin_) ? lastBin_ : size_t(at);
}

void CocRadiusSet::insert(double radius_px)
{
    if (std::isnan(radius_px))
        return;
    const size_t b = bin(radius_px);
    words_[b / 64] |= uint64_t(1) << (b % 64);
}

void CocRadiusSet::merge(const CocRadiusSet& other)
{
    for (size_t w = 0; w < std::min(words_.size(), other.words_.size()); ++w)
        words_[w] |= other.words_[w];
}

bool CocRadiusSet::meets(double lo_px, double hi_px) const
{
    if (!(hi_px >= lo_px) || hi_px < 0.0)
        return false;
    const size_t first = bin(std::max(0.0, lo_px)), last = bin(hi_px);
    for (size_t w = first / 64; w <= last / 64; ++w) {
        uint64_t bits = words_[w];
        if (w == first / 64)
            bits &= ~uint64_t(0) << (first % 64);
        if (w == last / 64 && last % 64 != 63)
            bits &= (uint64_t(1) << (last % 64 + 1)) - 1;
        if (bits != 0)
            return true;
    }
    return false;
}

bool CocRadiusSet::empty() const
{
    return std::none_of(words_.begin(), words_.end(), [](uint64_t w) { return w != 0; });
}

}  // namespace focus
