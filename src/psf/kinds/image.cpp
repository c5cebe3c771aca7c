// A bokeh kernel from an image: its luminance is the intensity, its larger dimension spans the CoC diameter.
// Each kernel pixel is a uniformly lit square, so eq. 23 is exact: a summed-area table gives the light of the
// kernel inside any pixel in O(1), and the tables change continuously with the CoC radius.
#include <algorithm>
#include <cmath>
#include <vector>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/strutil.h>

#include "psf/pixel_integration.h"
#include "psf/kinds/kinds.h"
#include "io/srgb.h"
#include "focus/image_io.h"

namespace focus::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Sub-samples per cell and axis when the kernel is resampled onto a turned grid: each turned cell takes the
/// mean of 16 points of the kernel, so a cell straddling an edge of the kernel gets a share of it.
constexpr int kTurnSubsamples = 4;

/// A width × height grid of intensities, cell (col, row) spanning [col, col + 1] × [row, row + 1].
struct KernelGrid {
    int width = 0, height = 0;
    std::vector<float> value;

    /// Zero outside the grid: the kernel is its rectangle.
    float at(int col, int row) const
    {
        if (col < 0 || row < 0 || col >= width || row >= height)
            return 0.0f;
        return value[size_t(row) * size_t(width) + size_t(col)];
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
KernelGrid luminanceOf(const OIIO::ImageBuf& image)
{
    const OIIO::ImageSpec& spec = image.spec();
    const bool encoded = isSrgbEncoded(image);
    KernelGrid grid{spec.width, spec.height, {}};
    grid.value.resize(size_t(spec.width) * size_t(spec.height));
    std::vector<float> pixel(size_t(spec.nchannels));
    for (int row = 0; row < spec.height; ++row)
        for (int col = 0; col < spec.width; ++col) {
            image.getpixel(spec.x + col, spec.y + row, pixel.data(), spec.nchannels);
            if (encoded)
                for (int c = 0; c < std::min(spec.nchannels, 3); ++c)
                    pixel[size_t(c)] = srgbToLinear(pixel[size_t(c)]);
            const float y = spec.nchannels >= 3 ? 0.2126f * pixel[0] + 0.7152f * pixel[1] + 0.0722f * pixel[2]
                                                : pixel[0];
            grid.value[size_t(row) * size_t(spec.width) + size_t(col)] = std::max(0.0f, y);
        }
    return grid;
}

/// The mean of `kernel` over kTurnSubsamples² points of the cell [x, x + 1] × [y, y + 1] (offsets from the
/// turned grid's centre) turned by the angle whose cosine and sine are given.
double meanOverTurnedCell(const KernelGrid& kernel, double cosine, double sine, double x, double y)
{
    double sum = 0.0;
    for (int j = 0; j < kTurnSubsamples; ++j)
        for (int i = 0; i < kTurnSubsamples; ++i) {
            const double px = x + (i + 0.5) / kTurnSubsamples, py = y + (j + 0.5) / kTurnSubsamples;
            sum += kernel.at(int(std::floor(cosine * px - sine * py + 0.5 * kernel.width)),
                             int(std::floor(sine * px + cosine * py + 0.5 * kernel.height)));
        }
    return sum / (kTurnSubsamples * kTurnSubsamples);
}

/// The kernel turned counter-clockwise as seen (y down) by the angle whose cosine and sine are given, on an
/// axis-aligned grid of the same cell size that holds the turned rectangle: the grid at offset p from its
/// centre reads the kernel at offset (cos·p.x − sin·p.y, sin·p.x + cos·p.y) from the kernel's centre.
KernelGrid turned(const KernelGrid& kernel, double cosine, double sine)
{
    if (sine == 0.0 && cosine == 1.0)
        return kernel;
    // The turned rectangle's bounding box; the tolerance keeps a quarter turn from gaining a column of zeros.
    const double width = std::abs(cosine) * kernel.width + std::abs(sine) * kernel.height;
    const double height = std::abs(sine) * kernel.width + std::abs(cosine) * kernel.height;
    KernelGrid grid{int(std::ceil(width - 1e-9)), int(std::ceil(height - 1e-9)), {}};
    grid.value.resize(size_t(grid.width) * size_t(grid.height));
    for (int row = 0; row < grid.height; ++row)
        for (int col = 0; col < grid.width; ++col)
            grid.value[size_t(row) * size_t(grid.width) + size_t(col)] =
                float(meanOverTurnedCell(kernel, cosine, sine, col - 0.5 * grid.width, row - 0.5 * grid.height));
    return grid;
}

/// ∫∫ of a grid's piecewise-constant intensity over any axis-aligned rectangle, from its summed-area table
/// S(i, j) = Σ of the cells left of column i and above row j: ∫₀ˣ∫₀ʸ is bilinear in each cell, so
/// interpolating S bilinearly is exact.
class SummedArea {
public:
    explicit SummedArea(const KernelGrid& grid) : width_(grid.width), height_(grid.height)
    {
        sums_.assign(size_t(width_ + 1) * size_t(height_ + 1), 0.0);
        for (int row = 0; row < height_; ++row)
            for (int col = 0; col < width_; ++col)
                sum(col + 1, row + 1) = grid.at(col, row) + sum(col, row + 1) + sum(col + 1, row) - sum(col, row);
    }

    /// In cell units, [x0, x1] × [y0, y1] with x0 ≤ x1 and y0 ≤ y1; zero outside the grid.
    double integral(const Rect& cells) const
    {
        return below(cells.x1, cells.y1) - below(cells.x0, cells.y1) - below(cells.x1, cells.y0)
               + below(cells.x0, cells.y0);
    }

private:
    double& sum(int i, int j) { return sums_[size_t(j) * size_t(width_ + 1) + size_t(i)]; }
    double sum(int i, int j) const { return sums_[size_t(j) * size_t(width_ + 1) + size_t(i)]; }

    /// ∫₀ˣ∫₀ʸ of the grid.
    double below(double x, double y) const
    {
        x = std::clamp(x, 0.0, double(width_));
        y = std::clamp(y, 0.0, double(height_));
        const int i = std::min(int(x), width_ - 1), j = std::min(int(y), height_ - 1);
        const double fx = x - i, fy = y - j;
        return (1.0 - fy) * ((1.0 - fx) * sum(i, j) + fx * sum(i + 1, j))
               + fy * ((1.0 - fx) * sum(i, j + 1) + fx * sum(i + 1, j + 1));
    }

    int width_, height_;
    std::vector<double> sums_;
};

class ImagePsf final : public Psf {
public:
    ImagePsf(const KernelGrid& kernel, double rotation_deg, double aspect)
        : aspect_(aspect), largerSide_(std::max(kernel.width, kernel.height)),
          grid_(turned(kernel, std::cos(rotation_deg * kPi / 180.0), std::sin(rotation_deg * kPi / 180.0))),
          summedArea_(grid_)
    {
    }

    double intensity(double x_px, double y_px, double cocRadius_px) const override
    {
        if (cocRadius_px < kPointCocRadius_px)
            return pointIntensity(x_px, y_px);
        const double scale = cellsPerPixel(cocRadius_px);
        return grid_.at(int(std::floor(x_px / aspect_ * scale + 0.5 * grid_.width)),
                        int(std::floor(y_px * scale + 0.5 * grid_.height)));
    }

    /// The turned grid's half-diagonal: every cell that can hold light.
    double supportRadius_px(double cocRadius_px) const override
    {
        return 0.5 * std::hypot(grid_.width, grid_.height) / cellsPerPixel(cocRadius_px) * std::max(aspect_, 1.0);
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
        // Eq. 23 in the grid's cells: the pixel unstretched (x / aspect), scaled and centred on the grid; its
        // light in cell units² is scale⁻² px² of the unstretched kernel, aspect times that stretched.
        const double scale = cellsPerPixel(cocRadius_px);
        const double toPixels = aspect_ / (scale * scale);
        const auto pixelWeight = [&](const Rect& pixel) {
            const Rect r = unstretched(pixel, aspect_);
            const double cx = 0.5 * grid_.width, cy = 0.5 * grid_.height;
            return toPixels
                   * summedArea_.integral({r.x0 * scale + cx, r.x1 * scale + cx, r.y0 * scale + cy, r.y1 * scale + cy});
        };
        fillTable(supportRadius_px(cocRadius_px), offsetX_px, offsetY_px, TableSymmetry::None, pixelWeight, table);
    }

private:
    /// Kernel pixels per image pixel: the larger side spans the CoC diameter.
    double cellsPerPixel(double cocRadius_px) const { return largerSide_ / (2.0 * cocRadius_px); }

    double aspect_;
    int largerSide_;
    KernelGrid grid_;  ///< the kernel turned by the rotation
    SummedArea summedArea_;
};

std::string whyUnusable(const PsfParams& params, const Lens&, int)
{
    if (!std::isfinite(params.rotation_deg))
        return "psf rotation must be a finite angle in degrees";
    return params.imagePath.empty() ? "psf image needs a kernel image file" : "";
}

std::unique_ptr<Psf> make(const PsfParams& params, const Lens&, int, std::string* error)
{
    const std::string& path = params.imagePath;
    OIIO::ImageBuf image;
    std::string why;
    if (!readImage(path, image, &why)) {
        if (error)
            *error = "psf image: " + why;
        return nullptr;
    }
    const KernelGrid kernel = luminanceOf(image);
    if (std::none_of(kernel.value.begin(), kernel.value.end(), [](float v) { return v > 0.0f; })) {
        if (error)
            *error = "psf image: " + path + ": the kernel has no positive luminance";
        return nullptr;
    }
    return std::make_unique<ImagePsf>(kernel, params.rotation_deg, params.aspect);
}

}  // namespace

const PsfKindEntry kImagePsfKind{PsfKind::Image, "image", whyUnusable, make};

}  // namespace focus::detail
