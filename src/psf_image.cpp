// A bokeh kernel from an image: its luminance is the intensity, its larger dimension spans the CoC diameter.
#include <algorithm>
#include <cmath>
#include <vector>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/strutil.h>

#include "detail/pixel_integration.h"
#include "detail/psf_kinds.h"
#include "detail/srgb.h"
#include "focus/image_io.h"

namespace focus::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Sub-samples per table pixel and axis. Tables read a level of the kernel's pyramid whose pixels are at least
/// half a table pixel wide, so the bilinear kernel is sampled at least 4 times per kernel pixel.
constexpr int kSubsamples = 8;
constexpr double kFinestKernelPixel_px = 0.5;

/// One level of the kernel's pyramid: a width × height grid of intensities, each level half the last.
struct KernelLevel {
    int width = 0, height = 0;
    std::vector<float> value;

    /// Clamped to the edge: the kernel fills its rectangle up to the border, and the caller cuts it there.
    float at(int col, int row) const
    {
        col = std::clamp(col, 0, width - 1);
        row = std::clamp(row, 0, height - 1);
        return value[size_t(row) * size_t(width) + size_t(col)];
    }

    /// Bilinear, with pixel centres at (col + ½, row + ½).
    double bilinear(double col, double row) const
    {
        const double c = col - 0.5, r = row - 0.5;
        const double c0 = std::floor(c), r0 = std::floor(r);
        const double fc = c - c0, fr = r - r0;
        const int i = int(c0), j = int(r0);
        return (1.0 - fr) * ((1.0 - fc) * at(i, j) + fc * at(i + 1, j))
               + fr * ((1.0 - fc) * at(i, j + 1) + fc * at(i + 1, j + 1));
    }

    /// The 2×2 box average; an odd edge repeats its last pixel, and the level reaches past the kernel's
    /// rectangle, which sample() cuts at the full-resolution edge.
    KernelLevel halved() const
    {
        KernelLevel half{(width + 1) / 2, (height + 1) / 2, {}};
        half.value.resize(size_t(half.width) * size_t(half.height));
        for (int row = 0; row < half.height; ++row)
            for (int col = 0; col < half.width; ++col)
                half.value[size_t(row) * size_t(half.width) + size_t(col)] =
                    0.25f * (at(2 * col, 2 * row) + at(2 * col + 1, 2 * row) + at(2 * col, 2 * row + 1)
                             + at(2 * col + 1, 2 * row + 1));
        return half;
    }
};

/// Whether the file holds sRGB-encoded values rather than light: as focus::defaultColorSpaceForFile decides
/// without a config, by its oiio:ColorSpace, else integer formats (PNG, JPEG, …) are sRGB and float ones linear.
bool isSrgbEncoded(const OIIO::ImageBuf& image)
{
    const std::string colorSpace = image.spec().get_string_attribute("oiio:ColorSpace");
    if (!colorSpace.empty())
        return OIIO::Strutil::iequals(colorSpace, "sRGB");
    return !image.nativespec().format.is_floating_point();
}

/// The image's luminance (Rec. 709 weights, or its only channel), in linear light, negatives clipped.
KernelLevel luminanceOf(const OIIO::ImageBuf& image)
{
    const OIIO::ImageSpec& spec = image.spec();
    const bool encoded = isSrgbEncoded(image);
    KernelLevel level{spec.width, spec.height, {}};
    level.value.resize(size_t(spec.width) * size_t(spec.height));
    std::vector<float> pixel(size_t(spec.nchannels));
    for (int row = 0; row < spec.height; ++row)
        for (int col = 0; col < spec.width; ++col) {
            image.getpixel(spec.x + col, spec.y + row, pixel.data(), spec.nchannels);
            if (encoded)
                for (int c = 0; c < std::min(spec.nchannels, 3); ++c)
                    pixel[size_t(c)] = srgbToLinear(pixel[size_t(c)]);
            const float y = spec.nchannels >= 3 ? 0.2126f * pixel[0] + 0.7152f * pixel[1] + 0.0722f * pixel[2]
                                                : pixel[0];
            level.value[size_t(row) * size_t(spec.width) + size_t(col)] = std::max(0.0f, y);
        }
    return level;
}

class ImagePsf final : public Psf {
public:
    ImagePsf(KernelLevel kernel, double rotation_deg, double aspect)
        : cosRotation_(std::cos(rotation_deg * kPi / 180.0)), sinRotation_(std::sin(rotation_deg * kPi / 180.0)),
          aspect_(aspect), largerSide_(std::max(kernel.width, kernel.height)),
          halfDiagonal_(0.5 * std::hypot(kernel.width, kernel.height))
    {
        pyramid_.push_back(std::move(kernel));
        while (std::max(pyramid_.back().width, pyramid_.back().height) > 1)
            pyramid_.push_back(pyramid_.back().halved());
    }

    double intensity(double x_px, double y_px, double cocRadius_px) const override
    {
        if (cocRadius_px < kPointCocRadius_px)
            return pointIntensity(x_px, y_px);
        return sample(0, x_px, y_px, cocRadius_px);
    }

    double supportRadius_px(double cocRadius_px) const override
    {
        return kernelPixel_px(cocRadius_px) * halfDiagonal_ * std::max(aspect_, 1.0);
    }
    bool hasQuadrantSymmetry() const override { return false; }
    bool hasPointSymmetry() const override { return false; }

    void integrateOverPixels(double cocRadius_px, double offsetX_px, double offsetY_px,
                             PsfTable& table) const override
    {
        if (cocRadius_px < kPointCocRadius_px) {
            makePointTable(table);
            return;
        }
        const int level = levelFor(cocRadius_px);
        // Eq. 23 by the midpoint rule on kSubsamples² points of each pixel.
        const auto pixelWeight = [&](const Rect& pixel) {
            const double dx = (pixel.x1 - pixel.x0) / kSubsamples, dy = (pixel.y1 - pixel.y0) / kSubsamples;
            double sum = 0.0;
            for (int j = 0; j < kSubsamples; ++j)
                for (int i = 0; i < kSubsamples; ++i)
                    sum += sample(level, pixel.x0 + (i + 0.5) * dx, pixel.y0 + (j + 0.5) * dy, cocRadius_px);
            return sum * dx * dy;
        };
        fillTable(supportRadius_px(cocRadius_px), offsetX_px, offsetY_px, false, pixelWeight, table);
    }

private:
    /// Width of a full-resolution kernel pixel in image pixels: the larger side spans the CoC diameter.
    double kernelPixel_px(double cocRadius_px) const { return 2.0 * cocRadius_px / largerSide_; }

    /// The finest pyramid level whose pixels are at least kFinestKernelPixel_px wide, so the kernel is
    /// prefiltered rather than aliased when it is shrunk below the pixel grid.
    int levelFor(double cocRadius_px) const
    {
        int level = 0;
        while (level + 1 < int(pyramid_.size()) && kernelPixel_px(cocRadius_px) * (1 << level) < kFinestKernelPixel_px)
            ++level;
        return level;
    }

    /// The kernel at image-plane offset (x, y) px: undo the x-stretch, then the rotation (counter-clockwise
    /// as seen, y down), then scale to kernel pixels of level 0 and of `level`.
    double sample(int level, double x_px, double y_px, double cocRadius_px) const
    {
        const double x = x_px / aspect_;
        const double kx = cosRotation_ * x - sinRotation_ * y_px;
        const double ky = sinRotation_ * x + cosRotation_ * y_px;
        const KernelLevel& full = pyramid_.front();
        const double scale = 1.0 / kernelPixel_px(cocRadius_px);
        const double col = kx * scale + 0.5 * full.width, row = ky * scale + 0.5 * full.height;
        if (col < 0.0 || row < 0.0 || col > full.width || row > full.height)
            return 0.0;  // the kernel is the image's rectangle, its larger side the CoC diameter
        const double toLevel = 1.0 / (1 << level);
        return pyramid_[size_t(level)].bilinear(col * toLevel, row * toLevel);
    }

    double cosRotation_, sinRotation_;
    double aspect_;
    int largerSide_;
    double halfDiagonal_;  ///< in kernel pixels
    std::vector<KernelLevel> pyramid_;
};

}  // namespace

std::unique_ptr<Psf> makeImagePsf(const std::string& path, double rotation_deg, double aspect, std::string* error)
{
    OIIO::ImageBuf image;
    std::string why;
    if (!readImage(path, image, &why)) {
        if (error)
            *error = "psf image: " + why;
        return nullptr;
    }
    KernelLevel kernel = luminanceOf(image);
    if (std::none_of(kernel.value.begin(), kernel.value.end(), [](float v) { return v > 0.0f; })) {
        if (error)
            *error = "psf image: " + path + ": the kernel has no positive luminance";
        return nullptr;
    }
    return std::make_unique<ImagePsf>(std::move(kernel), rotation_deg, aspect);
}

}  // namespace focus::detail
