// The circles of confusion an image holds, to the PSF ladder's finest spacing: what lets a bank integrate only
// the tables its samples use (psf_bank.h).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace focus {

/// A set of CoC radii (px) kept as occupied bins of kBinWidth_px, the ladder's spacing floor: inserting millions
/// of radii costs a bit each, and asking whether one lies in an interval costs the interval's bins / 64.
class CocRadiusSet {
public:
    static constexpr double kBinWidth_px = 1.0 / 1024.0;

    /// Radii are kept up to maxRadius_px; larger ones count as maxRadius_px.
    explicit CocRadiusSet(double maxRadius_px = 0.0);

    /// Adds |radius_px|; NaN is ignored.
    void insert(double radius_px);
    /// this ← this ∪ other; both must have been made with the same maxRadius_px.
    void merge(const CocRadiusSet& other);

    /// Whether a radius of the set lies in [lo_px, hi_px], to the bins' width: one in a bin that the interval
    /// meets counts, so the answer errs only towards yes.
    bool meets(double lo_px, double hi_px) const;
    bool empty() const;

private:
    size_t bin(double radius_px) const;

    size_t lastBin_ = 0;
    std::vector<uint64_t> words_;
};

}  // namespace focus
