#include "frame_sequence.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

namespace focus {

namespace {

/// A whole number of at most nine digits; false for anything else.
bool parseFrameNumber(const std::string& text, long long& number)
{
    if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
        return false;
    number = std::stoll(text);
    return true;
}

/// frames ← one part of a frame list, "A", "A-B", "A-BxN" or "A-ByN"; false with *error naming it.
bool appendFrameRange(const std::string& part, std::vector<int>& frames, std::string* error)
{
    static const std::regex range(R"(([0-9]+)(?:-([0-9]+)(?:([xy])([0-9]+))?)?)");
    std::smatch m;
    long long first = 0, last = 0, step = 1;
    const bool parsed = std::regex_match(part, m, range) && parseFrameNumber(m[1], first)
                        && (!m[2].matched || parseFrameNumber(m[2], last)) && (!m[4].matched || parseFrameNumber(m[4], step));
    if (!parsed || step < 1) {
        *error = "'" + part + "' is not a frame, a range A-B, or A-BxN / A-ByN with N at least 1";
        return false;
    }
    if (!m[2].matched)
        last = first;
    const bool complement = m[3] == "y";
    const long long count = std::llabs(last - first) + 1;
    const long long taken = complement ? count - (count + step - 1) / step : (count + step - 1) / step;
    if (size_t(taken) + frames.size() > kMostFrames) {
        *error = "more than " + std::to_string(kMostFrames) + " frames";
        return false;
    }
    const long long direction = last >= first ? 1 : -1;
    for (long long i = 0; i < count; ++i)
        if ((i % step == 0) != complement)
            frames.push_back(int(first + direction * i));
    return true;
}

bool parseFinite(const std::string& text, double& value)
{
    char* end = nullptr;
    value = std::strtod(text.c_str(), &end);
    return end != text.c_str() && *end == '\0' && std::isfinite(value);
}

}  // namespace

std::string FramePattern::at(int frame) const
{
    return prefix + OIIO::Strutil::fmt::format("{:0{}d}", frame, digits) + suffix;
}

std::optional<FramePattern> findFramePattern(const std::string& text, int framePadding)
{
    // oiiotool's: an optional frame list, then a run of # and @, or %0Nd, or %d.
    static const std::regex pattern(R"(((?:[0-9]+(?:-[0-9]+(?:[xy]-?[0-9]+)?)?)(?:,[0-9]+(?:-[0-9]+(?:[xy]-?[0-9]+)?)?)*)?)"
                                    R"(((?:#|@)+|%0([0-9])d|%d))");
    std::smatch m;
    if (!std::regex_search(text, m, pattern))
        return std::nullopt;
    FramePattern found;
    found.prefix = m.prefix();
    found.suffix = m.suffix();
    found.frameList = m[1];
    const std::string token = m[2];
    if (m[3].matched)
        found.digits = m[3].str()[0] - '0';
    else if (token != "%d")
        for (char c : token)
            found.digits += c == '#' ? 4 : 1;
    if (framePadding > 0 && (token[0] == '#' || token[0] == '@'))
        found.digits = framePadding;
    return found;
}

bool parseFrameList(const std::string& text, std::vector<int>& frames, std::string* error)
{
    std::string why;
    frames.clear();
    for (const std::string& part : OIIO::Strutil::splits(text, ","))
        if (!appendFrameRange(part, frames, &why)) {
            if (error)
                *error = "frames " + text + ": " + why;
            return false;
        }
    std::set<int> seen;
    for (int frame : frames)
        if (!seen.insert(frame).second) {
            if (error)
                *error = "frames " + text + ": frame " + std::to_string(frame) + " is listed twice";
            return false;
        }
    if (frames.empty() && error)
        *error = "frames " + text + " lists no frame";
    return !frames.empty();
}

std::vector<int> framesOnDisk(const FramePattern& pattern)
{
    if (pattern.suffix.find('/') != std::string::npos)
        return {};
    const size_t slash = pattern.prefix.rfind('/');
    const std::string folder =
        slash == std::string::npos ? "." : slash == 0 ? "/" : pattern.prefix.substr(0, slash);
    const std::string namePrefix = slash == std::string::npos ? pattern.prefix : pattern.prefix.substr(slash + 1);
    std::vector<int> frames;
    std::error_code ec;
    for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() <= namePrefix.size() + pattern.suffix.size() || !OIIO::Strutil::starts_with(name, namePrefix)
            || !OIIO::Strutil::ends_with(name, pattern.suffix))
            continue;
        const std::string digits =
            name.substr(namePrefix.size(), name.size() - namePrefix.size() - pattern.suffix.size());
        long long frame = 0;
        std::error_code typeError;
        // The name the pattern gives the frame, and no other spelling of it (0012 for #, not 012).
        if (parseFrameNumber(digits, frame) && pattern.at(int(frame)) == pattern.prefix.substr(0, slash + 1) + name
            && it->is_regular_file(typeError))
            frames.push_back(int(frame));
    }
    std::sort(frames.begin(), frames.end());
    return frames;
}

bool FrameKeys::read(const std::string& path, std::string* error)
{
    constexpr uintmax_t kLargestKeyFile_bytes = 16u << 20;
    keys_.clear();
    auto fail = [&](const std::string& why) {
        if (error)
            *error = path + ": " + why;
        keys_.clear();
        return false;
    };
    if (!OIIO::Filesystem::is_regular(path))
        return fail("no such key file (a text file of 'frame value' lines)");
    if (OIIO::Filesystem::file_size(path) > kLargestKeyFile_bytes)
        return fail("a key file of more than 16 MiB");
    std::ifstream in(path);
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        const std::vector<std::string> words = OIIO::Strutil::splits(line);
        if (words.empty() || words[0][0] == '#')
            continue;
        double frame = 0.0, value = 0.0;
        if (words.size() != 2 || !parseFinite(words[0], frame) || !parseFinite(words[1], value))
            return fail("line " + std::to_string(number) + ": '" + line + "' is not a frame and a value");
        if (!keys_.empty() && !(frame > keys_.back().first))
            return fail(OIIO::Strutil::fmt::format("line {}: frame {} does not follow frame {}", number, frame,
                                                   keys_.back().first));
        keys_.emplace_back(frame, value);
    }
    if (keys_.empty())
        return fail("no keys (a text file of 'frame value' lines)");
    return true;
}

double FrameKeys::at(double frame) const
{
    const auto after = std::upper_bound(keys_.begin(), keys_.end(), frame,
                                        [](double f, const std::pair<double, double>& key) { return f < key.first; });
    if (after == keys_.begin())
        return keys_.front().second;
    if (after == keys_.end())
        return keys_.back().second;
    const auto& [f0, v0] = *(after - 1);
    const auto& [f1, v1] = *after;
    return v0 + (v1 - v0) * (frame - f0) / (f1 - f0);
}

}  // namespace focus
