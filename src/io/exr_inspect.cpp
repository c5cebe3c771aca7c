#include "io/exr_inspect.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace focus::detail {

bool hasExrMagic(const std::string& path)
{
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return false;
    unsigned char magic[4] = {};
    const bool whole = ::pread(fd, magic, sizeof(magic), 0) == ssize_t(sizeof(magic));
    ::close(fd);
    return whole && magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01;
}

namespace {

using Source = ExrInspector::Source;

void recordError(exr_const_context_t context, exr_result_t code, const char* message)
{
    void* userdata = nullptr;
    if (exr_get_user_data(context, &userdata) != EXR_ERR_SUCCESS || !userdata)
        return;
    Source& source = *static_cast<Source*>(userdata);
    if (source.firstError.empty())
        source.firstError = message && *message ? message : exr_get_default_error_message(code);
}

int64_t readAt(exr_const_context_t, void* userdata, void* buffer, uint64_t size, uint64_t offset,
               exr_stream_error_func_ptr_t)
{
    const Source& source = *static_cast<const Source*>(userdata);
    uint64_t done = 0;
    while (done < size) {
        const ssize_t n = ::pread(source.fd, static_cast<char*>(buffer) + done, size - done, off_t(offset + done));
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            break;
        done += uint64_t(n);
    }
    return done == 0 && size > 0 ? -1 : int64_t(done);
}

int64_t fileSize(exr_const_context_t, void* userdata) { return static_cast<const Source*>(userdata)->size_bytes; }

uint64_t channelBytes(exr_pixel_type_t type) { return type == EXR_PIXEL_HALF ? 2 : 4; }

/// The most one packed byte of `compression` can unpack to; a chunk claiming more is damaged, and believing it
/// would let a file of a few hundred bytes demand gigabytes and minutes. Deflate (ZIP, ZIPS, under PXR24's
/// 3-byte floats and PIZ's bound) stops at 1032:1, a 258-byte match per two bits; OpenEXR's RLE at 64:1, a
/// two-byte run of 128; B44A at 32:3, a flat 4×4 block of halves in three bytes; PIZ's Huffman run codes at
/// 410:1, 256 values in ten bits; DWA zips run-length codes, 64 × 1032.
uint64_t maxExpansion(exr_compression_t compression)
{
    switch (compression) {
    case EXR_COMPRESSION_NONE: return 1;
    case EXR_COMPRESSION_RLE: return 64;
    case EXR_COMPRESSION_B44:
    case EXR_COMPRESSION_B44A: return 11;
    case EXR_COMPRESSION_ZIPS:
    case EXR_COMPRESSION_ZIP:
    case EXR_COMPRESSION_PIZ: return 1032;
    case EXR_COMPRESSION_PXR24: return 1032 * 4 / 3;
    default: return 64 * 1032;
    }
}

/// True when `packed` bytes of `compression` can hold `unpacked` bytes.
bool canUnpack(uint64_t packed, uint64_t unpacked, exr_compression_t compression)
{
    const uint64_t limit = maxExpansion(compression);
    return unpacked / limit + (unpacked % limit != 0) <= packed;
}

}  // namespace

ExrInspector::~ExrInspector()
{
    if (context_)
        exr_finish(&context_);
    if (source_.fd >= 0)
        ::close(source_.fd);
}

bool ExrInspector::fail(const std::string& why, std::string* error)
{
    if (error)
        *error = "damaged OpenEXR file: " + why;
    return false;
}

bool ExrInspector::fail(exr_result_t code, std::string* error)
{
    return fail(source_.firstError.empty() ? exr_get_default_error_message(code) : source_.firstError, error);
}

bool ExrInspector::open(const std::string& path, int part, ExrHeader& header, std::string* error)
{
    source_.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st {};
    if (source_.fd < 0 || ::fstat(source_.fd, &st) != 0) {
        if (error)
            *error = std::strerror(errno);
        return false;
    }
    source_.size_bytes = int64_t(st.st_size);
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = recordError;  // instead of printing to stderr
    init.user_data = &source_;
    init.read_fn = readAt;
    init.size_fn = fileSize;  // lets the core check every size it parses against the file
    // What the core would rebuild or step over, OpenEXR's C++ library that decodes the file reads otherwise
    // (it allocated 1.8 GB for a string attribute the core skipped as damaged): a chunk table must be whole,
    // and a problem reported while parsing the headers refuses the file even when the core carried on.
    init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
    if (exr_result_t rv = exr_start_read(&context_, path.c_str(), &init); rv != EXR_ERR_SUCCESS)
        return fail(rv, error);
    if (!source_.firstError.empty())
        return fail(source_.firstError, error);
    int parts = 0;
    exr_get_count(context_, &parts);
    if (part < 0 || part >= parts) {
        if (error)
            *error = "has no subimage " + std::to_string(part) + " (it has " + std::to_string(parts) + ")";
        return false;
    }
    part_ = part;
    return describePart(header, error);
}

bool ExrInspector::describePart(ExrHeader& header, std::string* error)
{
    exr_storage_t storage = EXR_STORAGE_SCANLINE;
    exr_attr_box2i_t window{};
    const exr_attr_chlist_t* channels = nullptr;
    for (exr_result_t rv : {exr_get_storage(context_, part_, &storage),
                            exr_get_compression(context_, part_, &compression_),
                            exr_get_data_window(context_, part_, &window),
                            exr_get_channels(context_, part_, &channels)})
        if (rv != EXR_ERR_SUCCESS)
            return fail(rv, error);
    if (!channels || channels->num_channels < 1)
        return fail(EXR_ERR_MISSING_REQ_ATTR, error);
    deep_ = storage == EXR_STORAGE_DEEP_SCANLINE || storage == EXR_STORAGE_DEEP_TILED;
    tiled_ = storage == EXR_STORAGE_TILED || storage == EXR_STORAGE_DEEP_TILED;
    header.deep = deep_;
    header.width = int64_t(window.max.x) - window.min.x + 1;
    header.height = int64_t(window.max.y) - window.min.y + 1;
    header.channels = channels->num_channels;
    header.pixelBytes = 0;
    for (int c = 0; c < channels->num_channels; ++c)
        header.pixelBytes += channelBytes(channels->entries[c].pixel_type);
    header.tileWidth = header.tileHeight = 0;
    if (tiled_) {
        uint32_t tileWidth = 0, tileHeight = 0;
        exr_tile_level_mode_t levels{};
        exr_tile_round_mode_t rounding{};
        if (exr_result_t rv = exr_get_tile_descriptor(context_, part_, &tileWidth, &tileHeight, &levels, &rounding);
            rv != EXR_ERR_SUCCESS)
            return fail(rv, error);
        header.tileWidth = tileWidth;
        header.tileHeight = tileHeight;
        // A tile larger than its image is legal (64² tiles on a 19×13 image), but the decoders allocate whole
        // tiles: a side past both the image's and any a writer uses is a damaged header, refused before that.
        constexpr int64_t kMostTileSide_px = 8192;
        if (std::max<int64_t>(tileWidth, 0) > std::max(header.width, kMostTileSide_px)
            || std::max<int64_t>(tileHeight, 0) > std::max(header.height, kMostTileSide_px))
            return fail("the header claims tiles of " + std::to_string(tileWidth) + " x " + std::to_string(tileHeight)
                            + " pixels on an image of " + std::to_string(header.width) + " x "
                            + std::to_string(header.height),
                        error);
    }
    return true;
}

bool ExrInspector::checkChunks(uint64_t* decodedBytes, std::string* error)
{
    int32_t chunks = 0;
    if (exr_result_t rv = exr_get_chunk_count(context_, part_, &chunks); rv != EXR_ERR_SUCCESS)
        return fail(rv, error);
    // The chunk table holds 8 bytes a chunk: a header claiming more chunks than the file can list is damaged,
    // and walking them would take time in proportion to the claim rather than to the file.
    if (uint64_t(chunks) * 8 > uint64_t(source_.size_bytes))
        return fail("the header claims " + std::to_string(chunks) + " chunks, more than a file of "
                        + std::to_string(source_.size_bytes) + " bytes can list",
                    error);
    *decodedBytes = 0;
    return tiled_ ? checkTileChunks(decodedBytes, error) : checkScanlineChunks(decodedBytes, error);
}

bool ExrInspector::checkScanlineChunks(uint64_t* decodedBytes, std::string* error)
{
    exr_attr_box2i_t window{};
    int32_t linesPerChunk = 1;
    exr_get_data_window(context_, part_, &window);
    exr_get_scanlines_per_chunk(context_, part_, &linesPerChunk);
    for (int64_t y = window.min.y; y <= window.max.y; y += linesPerChunk) {
        exr_chunk_info_t chunk{};
        if (exr_result_t rv = exr_read_scanline_chunk_info(context_, part_, int(y), &chunk); rv != EXR_ERR_SUCCESS)
            return fail(rv, error);
        if (!checkChunk(chunk, decodedBytes, error))
            return false;
    }
    return true;
}

bool ExrInspector::checkTileChunks(uint64_t* decodedBytes, std::string* error)
{
    int32_t tileWidth = 1, tileHeight = 1, levelWidth = 0, levelHeight = 0;
    exr_get_tile_sizes(context_, part_, 0, 0, &tileWidth, &tileHeight);
    exr_get_level_sizes(context_, part_, 0, 0, &levelWidth, &levelHeight);
    const int64_t tilesX = (int64_t(levelWidth) + tileWidth - 1) / tileWidth;
    const int64_t tilesY = (int64_t(levelHeight) + tileHeight - 1) / tileHeight;
    for (int64_t ty = 0; ty < tilesY; ++ty)
        for (int64_t tx = 0; tx < tilesX; ++tx) {
            exr_chunk_info_t chunk{};
            if (exr_result_t rv = exr_read_tile_chunk_info(context_, part_, int(tx), int(ty), 0, 0, &chunk);
                rv != EXR_ERR_SUCCESS)
                return fail(rv, error);
            if (!checkChunk(chunk, decodedBytes, error))
                return false;
        }
    return true;
}

bool ExrInspector::checkChunk(const exr_chunk_info_t& chunk, uint64_t* decodedBytes, std::string* error)
{
    const uint64_t countTableBytes = uint64_t(chunk.width) * uint64_t(chunk.height) * 4;
    const bool dataFits = canUnpack(chunk.packed_size, chunk.unpacked_size, compression_);
    const bool countsFit = !deep_ || canUnpack(chunk.sample_count_table_size, countTableBytes, compression_);
    *decodedBytes += chunk.unpacked_size;
    if (dataFits && countsFit)
        return true;
    return fail("chunk " + std::to_string(chunk.idx) + " claims to unpack "
                    + std::to_string(dataFits ? countTableBytes : chunk.unpacked_size) + " bytes of "
                    + (dataFits ? "sample counts" : "pixels") + " from "
                    + std::to_string(dataFits ? chunk.sample_count_table_size : chunk.packed_size)
                    + ", more than its compression can hold",
                error);
}

}  // namespace focus::detail
