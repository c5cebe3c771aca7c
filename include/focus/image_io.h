// Reading and writing images through OpenImageIO, with the safety a render farm needs: damaged or hostile files
// are refused with one line before they can crash, hang or exhaust the machine, and outputs appear whole or not
// at all.
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include <OpenImageIO/imagebuf.h>

namespace focus {

/// Channel name → the type a file stores it in.
using ChannelTypes = std::map<std::string, OIIO::TypeDesc>;

/// The memory a read may use when the caller sets no limit: half the physical memory, room for a frame's input,
/// its output and the work between beside the machine's other jobs.
uint64_t defaultMaxMemory_bytes();

/// "" when `needed_bytes` fits within `maxMemory_bytes` (0 = defaultMaxMemory_bytes()); else one line, "WHAT
/// needs about N, more than the memory limit of M (--maxmem)". Every allocation an input or an option can make
/// large is checked so before it is made.
std::string memoryLimitProblem(const std::string& what, double needed_bytes, uint64_t maxMemory_bytes);

/// Checks, before a pixel is decoded, that subimage `subimage` of `path` is a regular file OIIO can read, flat
/// or deep, within `maxMemory_bytes` (0 = defaultMaxMemory_bytes()). An OpenEXR file (by name or magic number)
/// is first parsed with OpenEXR's core library: its headers, and the leader of every chunk of the
/// full-resolution level against the file's size and the most its codec can expand, so a damaged file fails
/// here rather than crash, hang or exhaust memory in the decoder; a deep file's samples are counted from its
/// chunks, so a claim of billions is refused before one is allocated. False with a one-line *error naming the
/// file; *spec, when given, receives the subimage's spec.
bool checkImageFile(const std::string& path, int subimage, uint64_t maxMemory_bytes, std::string* error,
                    OIIO::ImageSpec* spec = nullptr);

/// Reads subimage `subimage` of `path` fully into memory as float (deep files as deep) once checkImageFile()
/// has passed. False with a one-line *error naming the file.
bool readImage(const std::string& path, OIIO::ImageBuf& dst, std::string* error, int subimage = 0,
               uint64_t maxMemory_bytes = 0);

/// Writes `src` to `path` atomically: to a temporary file of a random name in the same folder (never following
/// a file or symlink planted there), every write checked, synced, and read back (opened; decoded whole but for
/// OpenEXR), then renamed over `path`, so a reader never sees a partial file and a failure (a full disk, a
/// quota) leaves `path` as it was and nothing beside it. `path` may be the file `src` was read from; it may not
/// be a folder, a device or a pipe, and its extension chooses the format. `dataFormat` is an OIIO type name
/// ("half", "float", "uint8", …) given to every channel, or empty: then an OpenEXR file keeps each channel named
/// in `keepTypes` in its type there (an input's, channelTypesOf()) and stores the others as outputChannelType()
/// says, and other formats take their natural choice (uint8 for PNG). A type the format cannot hold is refused.
/// False with a one-line *error naming `path`.
bool writeImageAtomically(const OIIO::ImageBuf& src, const std::string& path, std::string* error,
                          const std::string& dataFormat = "", const ChannelTypes* keepTypes = nullptr);

/// The type an OpenEXR file stores each channel of `spec` in, by channel name: what a write keeps.
ChannelTypes channelTypesOf(const OIIO::ImageSpec& spec);

/// The OpenEXR type of a channel no input names: float for depth and the other data passes (isDataChannel:
/// Blender's far depth of 1e10 is infinite in half, and ids lose their integers above 2048), half for light.
OIIO::TypeDesc outputChannelType(const std::string& channelName);

/// Deletes the temporary file writeImageAtomically() or writeFogShape() is writing, if any. Async-signal-safe:
/// for a handler of SIGTERM and the like, so a killed process leaves no partial file behind either.
void removeUnfinishedOutput();

}  // namespace focus
