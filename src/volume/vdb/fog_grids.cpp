// Everything that touches OpenVDB: reading and listing grids, the per-thread probes (VolumeRayIntersector for
// the active spans, BoxSampler for trilinear values), the light-transmittance cache and writing generated fog.
#include "volume/vdb/fog_grids.h"

#include <algorithm>
#include <mutex>
#include <optional>

#include <OpenImageIO/parallel.h>
#include <OpenImageIO/strutil.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/RayIntersector.h>
#include <openvdb/tree/LeafManager.h>

#include "io/atomic_file.h"
#include "io/vdb_inspect.h"
#include "util/parallel.h"

namespace focus::detail {

struct FogGrids {
    openvdb::FloatGrid::ConstPtr density;
    openvdb::FloatGrid::ConstPtr emission;  ///< null when not used
    openvdb::Vec3SGrid::ConstPtr colour;    ///< null when not used
};

}  // namespace focus::detail

namespace focus {

namespace {

using Intersector = openvdb::tools::VolumeRayIntersector<openvdb::BoolGrid>;
using VdbRay = openvdb::math::Ray<double>;

void initialiseOpenVdb()
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::Vec3d toVdb(const Imath::V3d& v) { return {v.x, v.y, v.z}; }
Imath::V3d toImath(const openvdb::Vec3d& v) { return {v.x(), v.y(), v.z()}; }

/// Why the ray marcher cannot use `grid`'s transform; empty when it can.
std::string transformProblem(const openvdb::GridBase& grid)
{
    if (!grid.transform().isLinear())
        return "has a frustum (non-linear) transform";
    if (!grid.hasUniformVoxels())
        return "has non-cubic voxels";
    return "";
}

std::vector<std::string> gridNames(openvdb::io::File& file)
{
    std::vector<std::string> names;
    for (auto name = file.beginName(); name != file.endName(); ++name)
        names.push_back(*name);
    return names;
}

/// grid ← the grid `name` of `file` (left null when `name` is empty), checked for type and transform.
template <class GridT>
bool readGrid(openvdb::io::File& file, const std::string& name, typename GridT::ConstPtr& grid, std::string& why)
{
    if (name.empty())
        return true;
    if (!file.hasGrid(name)) {
        why = OIIO::Strutil::fmt::format("no grid '{}' (it has: {})", name, OIIO::Strutil::join(gridNames(file), ", "));
        return false;
    }
    const openvdb::GridBase::Ptr base = file.readGrid(name);
    grid = openvdb::gridConstPtrCast<GridT>(base);
    if (!grid)
        why = OIIO::Strutil::fmt::format("grid '{}' holds {} values, not {}", name, base->valueType(),
                                         openvdb::typeNameAsString<typename GridT::ValueType>());
    else if (const std::string problem = transformProblem(*grid); !problem.empty())
        why = "grid '" + name + "' " + problem;
    return why.empty();
}

/// Trilinear lookups in one grid through its own index ↔ world transform.
template <class GridT>
struct Trilinear {
    typename GridT::ConstAccessor accessor;
    openvdb::tools::GridSampler<typename GridT::ConstAccessor, openvdb::tools::BoxSampler> sampler;

    explicit Trilinear(const GridT& grid) : accessor(grid.getConstAccessor()), sampler(accessor, grid.transform()) {}
    typename GridT::ValueType operator()(const Imath::V3d& p) const { return sampler.wsSample(toVdb(p)); }
};

/// openvdb::io::File::write's archive, writing to any seekable stream: the grid offsets it records let
/// readers seek to each grid, as they can in every file io::File writes.
class CheckedArchive : public openvdb::io::Archive {
public:
    void writeSeekable(std::ostream& stream, const openvdb::GridCPtrVec& grids) const
    {
        write(stream, grids, /*seekable=*/true);
    }
};

/// Why the VDB file at `path` does not hold the grid `gridName`; "" when it does.
std::string problemReadingBack(const std::string& path, const std::string& gridName)
{
    try {
        openvdb::io::File file(path);
        file.open(false);
        return file.hasGrid(gridName) ? "" : "it has no grid '" + gridName + "'";
    } catch (const openvdb::Exception& e) {
        return e.what();
    }
}

}  // namespace

bool readFogVolume(const std::string& path, const FogGridNames& names, FogVolume& volume, std::string* error,
                   uint64_t maxMemory_bytes)
{
    if (const std::string problem = detail::vdbFileProblem(path, maxMemory_bytes); !problem.empty()) {
        *error = path + ": " + problem;
        return false;
    }
    initialiseOpenVdb();
    auto grids = std::make_shared<detail::FogGrids>();
    std::string why;
    try {
        openvdb::io::File file(path);
        file.open(false);  // read the voxels now rather than keep the file mapped
        if (names.density.empty())
            why = "no density grid named";
        else if (readGrid<openvdb::FloatGrid>(file, names.density, grids->density, why)
                 && readGrid<openvdb::FloatGrid>(file, names.emission, grids->emission, why))
            readGrid<openvdb::Vec3SGrid>(file, names.colour, grids->colour, why);
    } catch (const openvdb::Exception& e) {
        why = e.what();
    }
    if (!why.empty()) {
        *error = path + ": " + why;
        return false;
    }
    volume.source = path;
    volume.voxelSize = grids->density->voxelSize()[0];
    volume.grids = std::move(grids);
    return true;
}

bool listFogGrids(const std::string& path, std::vector<std::string>& names, std::string* error,
                  uint64_t maxMemory_bytes)
{
    if (const std::string problem = detail::vdbFileProblem(path, maxMemory_bytes); !problem.empty()) {
        *error = path + ": " + problem;
        return false;
    }
    initialiseOpenVdb();
    try {
        openvdb::io::File file(path);
        file.open(false);
        names = gridNames(file);
        return true;
    } catch (const openvdb::Exception& e) {
        *error = path + ": " + e.what();
        return false;
    }
}

namespace detail {

struct FogField::Impl {
    std::shared_ptr<const FogGrids> grids;
    VolumeOptions options;
    /// Every voxel a trilinear lookup of non-zero density touches: the active voxels and their 26 neighbours,
    /// active tiles expanded first so that they grow too. Null when the density has no active voxel.
    openvdb::BoolGrid::Ptr reach;
    std::unique_ptr<Intersector> intersector;    ///< over `reach`; probes take shallow copies
    openvdb::FloatGrid::Ptr lightTransmittance;  ///< over `reach`; null until cached; background 1
};

FogField::FogField(const FogVolume& volume, const VolumeOptions& options) : impl_(std::make_unique<Impl>())
{
    impl_->grids = volume.grids;
    impl_->options = options;
    const openvdb::FloatGrid& density = *volume.grids->density;
    if (density.empty())
        return;
    impl_->reach = openvdb::BoolGrid::create(false);
    impl_->reach->setTransform(density.transform().copy());
    impl_->reach->tree().topologyUnion(density.tree());
    openvdb::tools::dilateActiveValues(impl_->reach->tree(), 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::EXPAND_TILES);
    impl_->intersector = std::make_unique<Intersector>(*impl_->reach);
}

FogField::~FogField() = default;

void FogField::cacheLightTransmittance(const std::function<double(const Imath::V3d&, FogProbe&)>& transmittance,
                                       int nthreads)
{
    if (!impl_->reach)
        return;
    openvdb::FloatGrid::Ptr light = openvdb::FloatGrid::create(1.0f);
    light->setTransform(impl_->reach->transform().copy());
    light->tree().topologyUnion(impl_->reach->tree());
    light->tree().voxelizeActiveTiles();  // dilation folds full leaves into tiles; each voxel needs its own value
    openvdb::tree::LeafManager<openvdb::FloatTree> leaves(light->tree());
    OIIO::parallel_for_chunked(
        0, int64_t(leaves.leafCount()), 8,
        [&](int64_t begin, int64_t end) {
            FogProbe probe(*this);
            for (int64_t i = begin; i < end; ++i)
                for (auto voxel = leaves.leaf(size_t(i)).beginValueOn(); voxel; ++voxel)
                    voxel.setValue(float(transmittance(toImath(light->indexToWorld(voxel.getCoord())), probe)));
        },
        parallelItems(nthreads));
    impl_->lightTransmittance = light;
}

struct FogProbe::State {
    const FogField::Impl& field;
    std::optional<Intersector> intersector;
    Trilinear<openvdb::FloatGrid> density;
    std::optional<Trilinear<openvdb::FloatGrid>> emission;
    std::optional<Trilinear<openvdb::Vec3SGrid>> colour;
    std::optional<Trilinear<openvdb::FloatGrid>> lightTransmittance;
    std::vector<VdbRay::TimeSpan> hits;

    explicit State(const FogField::Impl& f) : field(f), density(*f.grids->density)
    {
        if (f.intersector)
            intersector.emplace(*f.intersector);
        if (f.grids->emission)
            emission.emplace(*f.grids->emission);
        if (f.grids->colour)
            colour.emplace(*f.grids->colour);
        if (f.lightTransmittance)
            lightTransmittance.emplace(*f.lightTransmittance);
    }
};

FogProbe::FogProbe(const FogField& field) : state_(std::make_unique<State>(*field.impl_)) {}

FogProbe::~FogProbe() = default;

void FogProbe::activeSpans(const Imath::V3d& origin, const Imath::V3d& unitDirection, std::vector<RaySpan>& spans)
{
    spans.clear();
    if (!state_->intersector)
        return;
    // From just past the origin (OpenVDB asserts t0 > 0; Ray's own default start) to a far end well beyond any
    // scene but finite: the index-space ray rescales it by the inverse voxel size.
    const VdbRay ray(toVdb(origin), toVdb(unitDirection), openvdb::math::Delta<double>::value(), 1e30);
    Intersector& intersector = *state_->intersector;
    if (!intersector.setWorldRay(ray))
        return;
    intersector.hits(state_->hits);
    // The intersector's times are along the index-space ray; for a linear transform world distance is
    // proportional to them.
    for (const VdbRay::TimeSpan& hit : state_->hits)
        spans.push_back({intersector.getWorldTime(hit.t0), intersector.getWorldTime(hit.t1)});
}

double FogProbe::extinction(const Imath::V3d& p)
{
    // Simulations leave small negative densities (overshoot); no fog amplifies light.
    return std::max(0.0, state_->field.options.densityScale * double(state_->density(p)));
}

FogPoint FogProbe::at(const Imath::V3d& p)
{
    const VolumeOptions& options = state_->field.options;
    FogPoint point;
    point.extinction = extinction(p);
    if (state_->emission)
        point.emission = std::max(0.0, options.emissionScale * double((*state_->emission)(p)));
    if (state_->colour) {
        const openvdb::Vec3s c = (*state_->colour)(p);
        point.albedo = Imath::C3f(c.x(), c.y(), c.z());
    } else {
        point.albedo = options.albedo;
    }
    if (state_->lightTransmittance)
        point.lightTransmittance = (*state_->lightTransmittance)(p);
    return point;
}

bool writeFogGrid(const std::string& path, const std::string& gridName, const Imath::V3d& corner,
                  const Imath::V3i& count, double voxelSize, const std::function<float(const Imath::V3d&)>& density,
                  std::string* error)
{
    AtomicFile file;  // first, so a destination that cannot be written is refused before the voxels are made
    if (!file.create(path, error))
        return false;
    initialiseOpenVdb();
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
    // Index (i, j, k) is the voxel centre corner + (i + ½, j + ½, k + ½)·voxelSize.
    openvdb::math::Transform::Ptr transform = openvdb::math::Transform::createLinearTransform(voxelSize);
    transform->postTranslate(toVdb(corner) + openvdb::Vec3d(0.5 * voxelSize));
    grid->setTransform(transform);
    openvdb::FloatGrid::Accessor voxels = grid->getAccessor();
    for (int k = 0; k < count.z; ++k)
        for (int j = 0; j < count.y; ++j)
            for (int i = 0; i < count.x; ++i)
                if (const float d = density(toImath(transform->indexToWorld(openvdb::Coord(i, j, k)))); d != 0.0f)
                    voxels.setValue(openvdb::Coord(i, j, k), d);
    grid->pruneGrid();  // uniform regions become tiles, as simulation output has them
    grid->setName(gridName);
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    try {
        AtomicFileStreambuf buffer(file);
        std::ostream stream(&buffer);
        CheckedArchive().writeSeekable(stream, openvdb::GridCPtrVec{grid});
    } catch (const openvdb::Exception& e) {
        *error = path + ": " + e.what();
        return false;
    }
    return file.commit([&](const std::string& written) { return problemReadingBack(written, gridName); }, error);
}

}  // namespace detail

}  // namespace focus
