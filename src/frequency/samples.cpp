#include "frequency/samples.h"

#include <algorithm>
#include <cmath>

#include "math/bessel.h"
#include "util/sampling.h"

namespace focus::detail {

namespace {

/// Independent streams of one spectrum's random numbers.
enum Stream : uint32_t { RingChoice = 1, RingJitter, Sign, Order };

/// The four streams' keys for one seed, hashed once rather than at every draw.
struct Streams {
    uint32_t key[4];
    explicit Streams(uint32_t seed)
        : key{hashPixel(0, 0, seed, RingChoice), hashPixel(0, 0, seed, RingJitter), hashPixel(0, 0, seed, Sign),
              hashPixel(0, 0, seed, Order)}
    {
    }
    double uniform(uint32_t i, Stream stream) const { return uniform01(i, key[stream - 1]); }
};

/// The first ring whose cumulative power reaches `target`.
size_t ringAt(const std::vector<double>& cumulative, double target)
{
    const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), target);
    return std::min(size_t(it - cumulative.begin()), cumulative.size() - 1);
}

using Weighted = std::pair<double, double>;  ///< a value and its weight

/// The value at which the weights of the values up to it, in increasing order, first reach `target`: by
/// selection rather than a sort (a grid pixel's thousands of samples were sorted for one percentile, a third of
/// the estimator's time). Three-way partitions around a median of three narrow the range holding it; the last
/// few are sorted. The largest value when the weights never reach the target.
double weightedPercentile(std::vector<Weighted>& items, double target)
{
    constexpr size_t kSorted = 32;
    double below = 0.0;  // the weight of the items known to lie before [first, last)
    auto first = items.begin(), last = items.end();
    while (size_t(last - first) > kSorted) {
        const double a = first->first, b = (first + (last - first) / 2)->first, c = (last - 1)->first;
        const double pivot = std::max(std::min(a, b), std::min(std::max(a, b), c));
        const auto less = std::partition(first, last, [&](const Weighted& w) { return w.first < pivot; });
        const auto equal = std::partition(less, last, [&](const Weighted& w) { return w.first == pivot; });
        if (equal == less)
            break;  // a pivot equal to nothing (not a number): no progress to make, sort what is left
        double lessWeight = 0.0, equalWeight = 0.0;
        for (auto it = first; it != less; ++it)
            lessWeight += it->second;
        for (auto it = less; it != equal; ++it)
            equalWeight += it->second;
        if (less != first && below + lessWeight >= target) {
            last = less;
        } else if (below + lessWeight + equalWeight >= target) {
            return pivot;
        } else {
            below += lessWeight + equalWeight;
            first = equal;
        }
    }
    std::sort(first, last);
    for (auto it = first; it != last; ++it) {
        below += it->second;
        if (below >= target)
            return it->first;
    }
    // Rounding (the partitions' sums against these) left the target just out of reach: the next value has it.
    return last != items.end() ? std::min_element(last, items.end())->first
                               : std::max_element(items.begin(), items.end())->first;
}

}  // namespace

std::vector<double> drawFrequencies(const RadialSpectrum& spectrum, int count, uint32_t seed)
{
    std::vector<double> cumulative(spectrum.power.size(), 0.0);
    for (size_t r = 1; r < spectrum.power.size(); ++r)
        cumulative[r] = cumulative[r - 1] + std::max(spectrum.power[r], 0.0);
    std::vector<double> frequencies(size_t(std::max(count, 0)));
    const Streams streams(seed);
    for (int i = 0; i < count; ++i) {
        // Stratified in the power, so the rings get their share of samples however few there are.
        const double target = (i + streams.uniform(uint32_t(i), RingChoice)) / count * cumulative.back();
        const double cycles = double(ringAt(cumulative, target)) - 0.5 + streams.uniform(uint32_t(i), RingJitter);
        const double sign = streams.uniform(uint32_t(i), Sign) < 0.5 ? -1.0 : 1.0;
        frequencies[size_t(i)] = sign * cycles / spectrum.window_px;
    }
    // Fisher–Yates, so that the k-th draw is not the k-th smallest: convolving two sample sets pairs them up.
    for (int i = count - 1; i > 0; --i)
        std::swap(frequencies[size_t(i)],
                  frequencies[std::min(size_t(i), size_t(streams.uniform(uint32_t(i), Order) * (i + 1)))]);
    return frequencies;
}

void addSurfaceSamples(std::vector<FrequencySample>& samples, const RadialSpectrum& spectrum, double coc_px,
                       int count, uint32_t seed)
{
    const double total = spectrum.acPower();
    if (!(total > 1e-12) || count < 1)
        return;
    for (double spatial : drawFrequencies(spectrum, count, seed))
        samples.push_back({spatial, coc_px * spatial, total / count});  // §3.3.1: the shear to the focus plane
}

void addOccluder(std::vector<FrequencySample>& samples, double coc_px, double contrastEnergy,
                 const RadialSpectrum& blocker, int count, uint32_t seed)
{
    if (!(blocker.acPower() > 0.0))
        return;
    for (int i = 0; i < count && contrastEnergy > 0.0; ++i)
        samples.push_back({0.0, 0.0, contrastEnergy / count});
    const std::vector<double> frequencies = drawFrequencies(blocker, int(samples.size()), seed);
    for (size_t i = 0; i < samples.size(); ++i) {
        samples[i].spatial += frequencies[i];
        samples[i].angular += coc_px * frequencies[i];  // a Dirac in angle at the occluder, sheared to the focus plane
    }
}

double apertureAmplitude(double angular)
{
    // 2J₁(πω)/(πω) on a table fine enough for linear interpolation (error < 1e-4): the estimator asks for
    // millions of values, each a Bessel series.
    constexpr double kStep = 1.0 / 64, kEnd = 128.0;
    static const std::vector<double> table = [] {
        std::vector<double> t(size_t(kEnd / kStep) + 2);
        t[0] = 1.0;
        for (size_t i = 1; i < t.size(); ++i)
            t[i] = 2.0 * besselJ1(M_PI * kStep * i) / (M_PI * kStep * i);
        return t;
    }();
    const double w = std::abs(angular);
    if (w >= kEnd)
        return 2.0 * besselJ1(M_PI * w) / (M_PI * w);
    const size_t i = size_t(w / kStep);
    const double t = w / kStep - double(i);
    return table[i] + t * (table[i + 1] - table[i]);
}

double aperturePower(double angular)
{
    const double a = apertureAmplitude(angular);
    return a * a;
}

double imageBandwidth(const std::vector<FrequencySample>& samples, double fraction)
{
    std::vector<std::pair<double, double>> passed;  // |ωs|, power after the aperture
    double total = 0.0;
    for (const FrequencySample& s : samples) {
        const double power = s.energy * aperturePower(s.angular);
        passed.emplace_back(std::abs(s.spatial), power);
        total += power;
    }
    if (!(total > 0.0))
        return 0.0;
    return weightedPercentile(passed, fraction * total);
}

double lensVariance(const std::vector<FrequencySample>& samples)
{
    return lensVariance(samples.data(), samples.data() + samples.size());
}

double lensVariance(const FrequencySample* first, const FrequencySample* last)
{
    double variance = 0.0;
    for (const FrequencySample* p = first; p != last; ++p) {
        const FrequencySample& s = *p;
        // A cosine of angular frequency ω and phase φ over the aperture has mean â(ω)·cos φ and mean square
        // (1 + â(2ω)·cos 2φ)/2; its variance, at the phase that makes it largest, in units of its power.
        const double k1 = apertureAmplitude(s.angular), k2 = apertureAmplitude(2.0 * s.angular);
        variance += s.energy * std::max(1.0 + k2 - 2.0 * k1 * k1, 1.0 - k2);
    }
    return variance;
}

}  // namespace focus::detail
