// The guard in front of OpenVDB's reader. OpenVDB 10 trusts the sizes a file states: a metadata string or
// value claiming 2 GB is allocated and read (filled from nowhere past the end of a small file), and the
// delayed-load record's leaf count is allocated at 9 bytes a leaf, so eight flipped bytes of a 200 KB file cost
// tens of seconds and tens of GB. The file's layout up to each grid's tree is walked here first, every size
// against the bytes that hold it, none of it allocated.
#pragma once
#include <cstdint>
#include <string>

namespace focus::detail {

/// Whether `path` is named .vdb or starts with the VDB magic number.
bool isVdbFile(const std::string& path);

/// "" when `path` is a regular file whose VDB header, file metadata, grid descriptors and each grid's metadata
/// are consistent with its length (format versions 222–224: OpenVDB 3 on, with grid offsets, as io::File
/// writes them), and whose grids' in-memory size as they record it fits `maxMemory_bytes` (0 =
/// defaultMaxMemory_bytes()); else why not, in a few words.
std::string vdbFileProblem(const std::string& path, uint64_t maxMemory_bytes);

}  // namespace focus::detail
