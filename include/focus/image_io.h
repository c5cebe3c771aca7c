// Reading and writing images through OpenImageIO, with the safety a render farm needs.
#pragma once
#include <string>

#include <OpenImageIO/imagebuf.h>

namespace focus {

/// Reads subimage `subimage` of `path` fully into memory as float. False with a one-line *error naming the file.
bool readImage(const std::string& path, OIIO::ImageBuf& dst, std::string* error, int subimage = 0);

/// Writes `src` to `path` atomically: to a temporary file in the same folder, then renamed over `path`, so a
/// reader never sees a partial file and a failure leaves nothing behind. `dataFormat` is an OIIO type name
/// ("half", "float", "uint8", …) or empty for the format's natural choice (half for EXR, uint8 for PNG).
bool writeImageAtomically(const OIIO::ImageBuf& src, const std::string& path, std::string* error,
                          const std::string& dataFormat = "");

}  // namespace focus
