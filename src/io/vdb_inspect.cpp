// The layout walked (OpenVDB's io/Archive.cc, io/GridDescriptor.cc, Metadata.cc, io/DelayedLoadMetadata.cc):
//   header: int64 magic, uint32 format version, 2 × uint32 library version, char "has grid offsets", 36-char UUID
//   file metadata: uint32 count, then per entry string name, string type, uint32 size, the value's bytes
//   int32 grid count, then per grid: string name, string type, string instance parent, int64 grid, block and
//   end positions; at the grid position uint32 compression, the grid's metadata, its transform (a type name
//   string, then the map), the tree's topology up to the block position, its buffers up to the end position.
// Strings are a uint32 length and that many bytes.
#include "io/vdb_inspect.h"

#include <OpenImageIO/strutil.h>

#include <fstream>

#include "focus/image_io.h"
#include "io/input_file.h"

namespace focus::detail {

namespace {

constexpr int64_t kVdbMagic = 0x56444220;
constexpr uint32_t kFirstFormatVersion = 222;  ///< per-grid compression: OpenVDB 3.0 on
constexpr uint32_t kLastFormatVersion = 224;   ///< OpenVDB 10's
constexpr uint64_t kUuidChars = 36;
/// Names and types are read only to recognise the few entries checked further; longer ones are skipped.
constexpr uint32_t kLongestNameRead = 256;
/// OpenVDB pads short arrays to 128 bytes before Blosc compresses them.
constexpr uint64_t kBloscPadding_bytes = 128;

/// Reads a stretch [position, end) of the file in order. Every claim is checked against the bytes left before
/// `end`; the first problem is kept and every later read fails.
class Cursor {
public:
    Cursor(std::ifstream& in, uint64_t position, uint64_t end) : in_(&in), position_(position), end_(end) {}

    uint64_t position() const { return position_; }
    uint64_t left() const { return end_ - position_; }
    const std::string& problem() const { return problem_; }

    bool fail(const std::string& why)
    {
        if (problem_.empty())
            problem_ = why;
        return false;
    }

    template <class T>
    bool read(T& value, const char* what)
    {
        if (!problem_.empty())
            return false;
        if (sizeof(T) > left())
            return fail(OIIO::Strutil::fmt::format("it ends inside the {} at byte {}", what, position_));
        in_->seekg(std::streamoff(position_));
        in_->read(reinterpret_cast<char*>(&value), sizeof(T));
        position_ += sizeof(T);
        return bool(*in_) || fail("it cannot be read");
    }

    bool skip(uint64_t bytes, const std::string& what)
    {
        if (!problem_.empty())
            return false;
        if (bytes > left())
            return fail(OIIO::Strutil::fmt::format("the {} claims {} bytes at byte {}, where {} are left", what, bytes,
                                                   position_, left()));
        position_ += bytes;
        return true;
    }

    /// A cursor over the next `bytes`, which this one steps over; empty after a problem, which it keeps.
    Cursor take(uint64_t bytes, const std::string& what)
    {
        const uint64_t start = position_;
        if (!skip(bytes, what))
            return Cursor(*in_, position_, position_);
        return Cursor(*in_, start, position_);
    }

    /// Keeps `inner`'s problem as this cursor's.
    bool absorb(const Cursor& inner) { return inner.problem_.empty() || fail(inner.problem_); }

    /// A length-prefixed string; its text when short enough to be one the checks recognise.
    bool string(std::string& text, const std::string& what)
    {
        uint32_t length = 0;
        if (!read(length, what.c_str()))
            return false;
        text.clear();
        if (length > left())
            return skip(length, what);
        if (length <= kLongestNameRead) {
            text.resize(length);
            in_->seekg(std::streamoff(position_));
            in_->read(text.data(), length);
        }
        return skip(length, what);
    }

private:
    std::ifstream* in_;
    uint64_t position_;
    uint64_t end_;
    std::string problem_;
};

/// The delayed-load record (io/DelayedLoadMetadata.cc): uint32 leaf count, then a mask byte and a compressed
/// size (int64) per leaf, each array raw or Blosc-compressed behind a uint32 byte count (0 = raw; for the
/// sizes 0xffffffff = absent). OpenVDB allocates both arrays at the count and at what Blosc's header claims.
/// Every leaf takes at least a byte of the grid's topology, which bounds the count.
bool checkDelayedLoad(Cursor& value, uint64_t topologyBytes)
{
    uint32_t leaves = 0;
    if (!value.read(leaves, "delayed-load record"))
        return false;
    if (leaves > topologyBytes)
        return value.fail(OIIO::Strutil::fmt::format("the delayed-load record claims {} leaves in a tree of {} bytes",
                                                     leaves, topologyBytes));
    for (const uint64_t bytesPerLeaf : {uint64_t(1), uint64_t(8)}) {
        uint32_t packed = 0;
        if (!value.read(packed, "delayed-load record"))
            return false;
        if (bytesPerLeaf == 8 && packed == 0xffffffffu)
            return true;
        if (packed == 0) {
            if (!value.skip(uint64_t(leaves) * bytesPerLeaf, "delayed-load record"))
                return false;
            continue;
        }
        // Blosc's 16-byte header: version, version, flags, type size, uint32 unpacked bytes, block size, packed.
        uint8_t head[4];
        uint32_t unpacked = 0;
        const uint64_t start = value.position();
        if (!value.read(head, "delayed-load record") || !value.read(unpacked, "delayed-load record"))
            return false;
        if (unpacked > uint64_t(leaves) * bytesPerLeaf + kBloscPadding_bytes)
            return value.fail(OIIO::Strutil::fmt::format(
                "the delayed-load record's compressed block claims {} bytes for {} leaves", unpacked, leaves));
        if (!value.skip(packed - std::min<uint64_t>(packed, value.position() - start), "delayed-load record"))
            return false;
    }
    return true;
}

/// A metadata map (MetaMap::readMeta) within the cursor's stretch. *memory_bytes grows by the grid's own
/// record of its size in memory, "file_mem_bytes".
bool checkMetadata(Cursor& in, uint64_t topologyBytes, double* memory_bytes)
{
    uint32_t count = 0;
    if (!in.read(count, "metadata count"))
        return false;
    if (count > in.left() / 12)  // each entry: two string lengths and a value size at least
        return in.fail(OIIO::Strutil::fmt::format("its metadata claims {} entries in {} bytes", count, in.left()));
    for (uint32_t i = 0; i < count; ++i) {
        std::string name, type;
        uint32_t size = 0;
        if (!in.string(name, "metadata name") || !in.string(type, "metadata type of '" + name + "'")
            || !in.read(size, "metadata size"))
            return false;
        Cursor value = in.take(size, "metadata '" + name + "'");
        int64_t bytes = 0;
        if (type == "__delayedload" && size > 0)
            checkDelayedLoad(value, topologyBytes);
        else if (name == "file_mem_bytes" && type == "int64" && size == sizeof(bytes) && value.read(bytes, "size"))
            *memory_bytes += double(std::max<int64_t>(bytes, 0));
        if (!in.absorb(value))
            return false;
    }
    return in.problem().empty();
}

/// One grid: its descriptor at the cursor, then its body where the descriptor says, up to its tree.
bool checkGrid(Cursor& in, std::ifstream& file, uint64_t fileSize, double* memory_bytes)
{
    std::string name, type, parent;
    int64_t gridAt = 0, blocksAt = 0, endAt = 0;
    if (!in.string(name, "grid name") || !in.string(type, "grid type of '" + name + "'")
        || !in.string(parent, "instance parent of '" + name + "'") || !in.read(gridAt, "grid position")
        || !in.read(blocksAt, "grid position") || !in.read(endAt, "grid position"))
        return false;
    if (!(int64_t(in.position()) <= gridAt && gridAt <= blocksAt && blocksAt <= endAt
          && uint64_t(endAt) <= fileSize))
        return in.fail(OIIO::Strutil::fmt::format("grid '{}' claims bytes {}–{} of a file of {}", name, gridAt, endAt,
                                                  fileSize));
    Cursor body(file, uint64_t(gridAt), uint64_t(blocksAt));
    uint32_t compression = 0;
    std::string transform;
    if (body.read(compression, "grid compression") && checkMetadata(body, uint64_t(blocksAt - gridAt), memory_bytes))
        body.string(transform, "transform of '" + name + "'");
    if (!in.absorb(body))
        return false;
    in = Cursor(file, uint64_t(endAt), fileSize);
    return true;
}

}  // namespace

bool isVdbFile(const std::string& path)
{
    if (OIIO::Strutil::iends_with(path, ".vdb"))
        return true;
    std::ifstream file(path, std::ios::binary);
    int64_t magic = 0;
    return file.read(reinterpret_cast<char*>(&magic), sizeof(magic)) && magic == kVdbMagic;
}

std::string vdbFileProblem(const std::string& path, uint64_t maxMemory_bytes)
{
    if (std::string problem = inputFileProblem(path, "a VDB file"); !problem.empty())
        return problem;
    std::ifstream file(path, std::ios::binary | std::ios::ate);
    if (!file)
        return "cannot be opened";
    const uint64_t fileSize = uint64_t(file.tellg());
    Cursor in(file, 0, fileSize);
    int64_t magic = 0;
    uint32_t version = 0, library[2] = {0, 0};
    char hasGridOffsets = 0;
    if (!in.read(magic, "header") || magic != kVdbMagic)
        return in.problem().empty() ? "is not a VDB file" : in.problem();
    if (!in.read(version, "header") || !in.read(library, "header") || !in.read(hasGridOffsets, "header"))
        return in.problem();
    if (version < kFirstFormatVersion || version > kLastFormatVersion)
        return OIIO::Strutil::fmt::format("has VDB format version {}; versions {}–{} (OpenVDB 3 to 10) are read",
                                          version, kFirstFormatVersion, kLastFormatVersion);
    if (!hasGridOffsets)
        return "has no grid offsets (it was written as a stream), so its grids cannot be checked before reading";
    double memory_bytes = 0.0;
    int32_t grids = 0;
    if (!in.skip(kUuidChars, "UUID") || !checkMetadata(in, fileSize, &memory_bytes) || !in.read(grids, "grid count"))
        return "is damaged: " + in.problem();
    if (grids < 0 || uint64_t(grids) > in.left() / 36)  // a descriptor: three string lengths, three positions
        return OIIO::Strutil::fmt::format("is damaged: it claims {} grids in {} bytes", grids, in.left());
    for (int32_t g = 0; g < grids; ++g)
        if (!checkGrid(in, file, fileSize, &memory_bytes))
            return "is damaged: " + in.problem();
    return memoryLimitProblem("reading its grids (as they record their size)", memory_bytes, maxMemory_bytes);
}

}  // namespace focus::detail
