// The first check of every file the library reads: it must be a regular file. A folder, a pipe or a device
// (/dev/zero, a FIFO nobody writes to) could block a read forever or never end.
#pragma once
#include <string>

namespace focus::detail {

/// "" when `path` is a regular file; else why it cannot be read as `what` ("an image file", "a scene file"):
/// "no such file", "is a folder, not WHAT", "is not a regular file (a device or a pipe)", or the system's reason.
std::string inputFileProblem(const std::string& path, const std::string& what);

}  // namespace focus::detail
