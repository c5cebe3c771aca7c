// What an OpenEXR file claims about itself, read with OpenEXR's core library before OIIO's reader (OpenEXR's
// C++ library) decodes a pixel. The core checks every header field and chunk leader against the file's size;
// damaged files that make OpenEXR 3.1's C++ library crash, hang or allocate without bound fail here first.
#pragma once
#include <OpenEXR/openexr.h>

#include <cstdint>
#include <string>

namespace focus::detail {

/// One part of an OpenEXR file as its header describes it.
struct ExrHeader {
    bool deep = false;
    int64_t width = 0;        ///< data window, pixels
    int64_t height = 0;
    int channels = 0;
    uint64_t pixelBytes = 0;  ///< one pixel (deep: one sample) of every channel, in the file's own types
    int64_t tileWidth = 0;    ///< tiled parts: one tile, pixels, as the header claims it (0 for scanlines)
    int64_t tileHeight = 0;
};

/// True when the file at `path` starts with OpenEXR's magic number.
bool hasExrMagic(const std::string& path);

/// An OpenEXR file opened for inspection: its headers on open(), the chunks of one part on demand.
class ExrInspector {
public:
    ExrInspector() = default;
    ExrInspector(const ExrInspector&) = delete;
    ExrInspector& operator=(const ExrInspector&) = delete;
    ~ExrInspector();

    /// Parses every header of `path` and describes part `part`; false with a one-line *error when the file is
    /// damaged or has no such part.
    bool open(const std::string& path, int part, ExrHeader& header, std::string* error);

    /// Reads the leader of every chunk of the part's full-resolution level; *decodedBytes gets what they unpack
    /// to (deep: the samples' data). False with a one-line *error when the chunk table does not fit the file, a
    /// chunk is missing or lies outside it, or a chunk (or deep sample-count table) claims to unpack to more
    /// than its codec can make of its packed size.
    bool checkChunks(uint64_t* decodedBytes, std::string* error);

    /// The file as the core reads it, through this object; public for the C callbacks.
    struct Source {
        int fd = -1;
        int64_t size_bytes = 0;
        std::string firstError;  ///< the first message the core reported
    };

private:
    bool describePart(ExrHeader& header, std::string* error);
    bool fail(const std::string& why, std::string* error);
    bool fail(exr_result_t code, std::string* error);
    bool checkScanlineChunks(uint64_t* decodedBytes, std::string* error);
    bool checkTileChunks(uint64_t* decodedBytes, std::string* error);
    bool checkChunk(const exr_chunk_info_t& chunk, uint64_t* decodedBytes, std::string* error);

    Source source_;
    exr_context_t context_ = nullptr;
    int part_ = 0;
    bool deep_ = false;
    bool tiled_ = false;
    exr_compression_t compression_ = EXR_COMPRESSION_NONE;
};

}  // namespace focus::detail
