// A polygonal iris: `blades` straight blades whose edges bow toward the circumscribed circle as `roundness`
// goes from 0 to 1. Angles run counter-clockwise as seen in the image (whose y axis points down).
#include <algorithm>
#include <cmath>
#include <vector>

#include "psf/pixel_integration.h"
#include "math/polygon_clip.h"
#include "psf/kinds/kinds.h"

namespace focus::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// A rounded iris is integrated as the polygon through this many points of its outline per turn: the chords
/// cut off ~(2π/720)²/12 ≈ 6e-6 of a circle's area.
constexpr int kOutlinePointsPerTurn = 720;

class BladesPsf final : public Psf {
public:
    BladesPsf(int blades, double rotation_deg, double roundness, double aspect)
        : blades_(blades), rotation_rad_(rotation_deg * kPi / 180.0), roundness_(roundness), aspect_(aspect),
          quadrantSymmetric_(roundness == 1.0 || (blades % 2 == 0 && isMultipleOf(rotation_deg, 180.0 / blades))),
          pointSymmetric_(roundness == 1.0 || blades % 2 == 0)
    {
    }

    double intensity(double x_px, double y_px, double cocRadius_px) const override
    {
        if (cocRadius_px < kPointCocRadius_px)
            return pointIntensity(x_px, y_px);
        const double x = x_px / aspect_, up = -y_px;
        return std::hypot(x, up) <= cocRadius_px * outlineRadius(std::atan2(up, x)) ? 1.0 : 0.0;
    }

    double supportRadius_px(double cocRadius_px) const override { return cocRadius_px * std::max(aspect_, 1.0); }
    bool hasQuadrantSymmetry() const override { return quadrantSymmetric_; }
    bool hasPointSymmetry() const override { return pointSymmetric_; }

    void integrateOverPixels(double cocRadius_px, double offsetX_px, double offsetY_px,
                             PsfTable& table) const override
    {
        if (cocRadius_px < kPointCocRadius_px) {
            makePointTable(table);
            return;
        }
        const std::vector<Point2> iris = outline(cocRadius_px);
        const double inradius = polygonInradius(iris);
        // Eq. 23 of an indicator: the iris' area inside each pixel, in its unstretched frame, times aspect.
        // Pixels wholly inside the inscribed circle or outside the circumscribed one skip the clipping.
        const auto pixelWeight = [&](const Rect& pixel) {
            const Rect r = unstretched(pixel, aspect_);
            if (nearestDistance(r) >= cocRadius_px)
                return 0.0;
            const double area = farthestDistance(r) <= inradius ? (r.x1 - r.x0) * (r.y1 - r.y0)
                                                                : polygonAreaInRect(iris, r);
            return aspect_ * area;
        };
        fillTable(supportRadius_px(cocRadius_px), offsetX_px, offsetY_px,
                  quadrantSymmetric_ ? TableSymmetry::Quadrant : TableSymmetry::None, pixelWeight, table);
    }

private:
    static bool isMultipleOf(double value, double step)
    {
        const double q = value / step;
        return std::abs(q - std::round(q)) < 1e-9;
    }

    /// The outline's distance from the centre at angle theta (counter-clockwise from +x), for a unit CoC
    /// radius: the polygon's edge, 1 at a vertex and cos(π/n) mid-edge, blended toward the circle.
    double outlineRadius(double theta) const
    {
        const double sector = 2.0 * kPi / blades_;
        const double fromMidEdge = std::fmod(std::fmod(theta - rotation_rad_, sector) + sector, sector) - 0.5 * sector;
        const double polygon = std::cos(0.5 * sector) / std::cos(fromMidEdge);
        return (1.0 - roundness_) * polygon + roundness_;
    }

    /// Outline points in table coordinates (y down), unstretched: the vertices, and between them enough
    /// points of a rounded edge to follow its curve.
    std::vector<Point2> outline(double cocRadius_px) const
    {
        const int perBlade = roundness_ == 0.0 ? 1 : (kOutlinePointsPerTurn + blades_ - 1) / blades_;
        std::vector<Point2> points;
        points.reserve(size_t(blades_ * perBlade));
        for (int i = 0; i < blades_ * perBlade; ++i) {
            const double theta = rotation_rad_ + 2.0 * kPi * i / (blades_ * perBlade);
            const double r = cocRadius_px * outlineRadius(theta);
            points.push_back({r * std::cos(theta), -r * std::sin(theta)});
        }
        return points;
    }

    /// A lower bound on the radius of the circle about the centre inside a polygon star-shaped about it: the
    /// distance to the nearest edge line (a lightly rounded outline is not convex near its vertices).
    static double polygonInradius(const std::vector<Point2>& polygon)
    {
        double inradius = INFINITY;
        for (size_t i = 0; i < polygon.size(); ++i) {
            const Point2& a = polygon[i];
            const Point2& b = polygon[(i + 1) % polygon.size()];
            inradius = std::min(inradius, std::abs(a.x * b.y - b.x * a.y) / std::hypot(b.x - a.x, b.y - a.y));
        }
        return inradius;
    }

    int blades_;
    double rotation_rad_;
    double roundness_;
    double aspect_;
    bool quadrantSymmetric_;
    bool pointSymmetric_;
};

std::string whyUnusable(const PsfParams& params, const Lens&, int)
{
    if (params.blades < 3)
        return "psf blades=" + std::to_string(params.blades) + ": an iris needs at least 3 blades";
    if (!(params.roundness >= 0.0 && params.roundness <= 1.0))
        return psfParamProblem("roundness", params.roundness, "must lie in [0, 1]");
    if (!std::isfinite(params.rotation_deg))
        return "psf rotation must be a finite angle in degrees";
    return "";
}

std::unique_ptr<Psf> make(const PsfParams& params, const Lens&, int, std::string*)
{
    return std::make_unique<BladesPsf>(params.blades, params.rotation_deg, params.roundness, params.aspect);
}

}  // namespace

const PsfKindEntry kBladesPsfKind{PsfKind::Blades, "blades", whyUnusable, make};

}  // namespace focus::detail
