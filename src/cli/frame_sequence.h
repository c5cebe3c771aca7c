// Frame sequences in oiiotool's syntax, the pure part: frame patterns in file names, frame lists, the frames of
// a pattern's files on disk, and animated values read from key files (a focus pull).
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace focus {

/// The most frames one command line runs: a list longer than this is a typo, not a shot.
constexpr size_t kMostFrames = 1000000;

/// A frame pattern in an argument: `#` (four digits each), `@` (one digit each), `%0Nd` (N digits) or `%d`,
/// optionally preceded by the frames it names, as oiiotool reads them ("shot.1001-1100#.exr").
struct FramePattern {
    std::string prefix;     ///< the argument's text before the pattern
    std::string suffix;     ///< and after it
    int digits = 0;         ///< zero-padded width of the frame number; 0: as many as it needs
    std::string frameList;  ///< "1001-1100" for "shot.1001-1100#.exr"; empty when the argument names none

    /// The argument for `frame`: prefix, the number padded to `digits`, suffix.
    std::string at(int frame) const;
};

/// The first frame pattern in `text`, nullopt when it has none. framePadding (1–9) > 0 sets the width of `#`
/// and `@` patterns (oiiotool's --framepadding); `%0Nd` keeps its N.
std::optional<FramePattern> findFramePattern(const std::string& text, int framePadding = 0);

/// frames ← "1001-1100", "1-10x2" (every second), "1-10y2" (the others), "10-1" (counting down), or a
/// comma-separated list of those, oiiotool's syntax. False with *error naming the part that is not one, a
/// frame listed twice, or more than kMostFrames frames.
bool parseFrameList(const std::string& text, std::vector<int>& frames, std::string* error);

/// The frames whose files `pattern` names exist on disk (regular files, the number at least `digits` wide),
/// ascending. Only the file name may hold the pattern; empty when its folder cannot be read.
std::vector<int> framesOnDisk(const FramePattern& pattern);

/// An animated value: (frame, value) keys in increasing frame order, linear between them, held before the
/// first and after the last.
class FrameKeys {
public:
    /// Reads a text file of "frame value" lines (blank lines and lines starting with # skipped); false with
    /// *error naming the file and line when one is not a frame and a finite value, or frames do not increase.
    bool read(const std::string& path, std::string* error);
    double at(double frame) const;
    const std::vector<std::pair<double, double>>& keys() const { return keys_; }

private:
    std::vector<std::pair<double, double>> keys_;
};

}  // namespace focus
