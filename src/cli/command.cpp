#include "focus/cli/command.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/strutil.h>
#include <OpenImageIO/sysutil.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <sys/stat.h>
#include <iostream>
#include <limits>
#include <unistd.h>

namespace focus {

Modifiers Modifiers::parse(const std::string& argument, std::string* command)
{
    Modifiers m;
    parse(argument, command, m, nullptr);
    return m;
}

bool Modifiers::parse(const std::string& argument, std::string* command, Modifiers& modifiers, std::string* error)
{
    std::vector<std::string> parts = OIIO::Strutil::splits(argument, ":");
    if (command)
        *command = parts.empty() ? argument : parts[0];
    modifiers.values_.clear();
    for (size_t i = 1; i < parts.size(); ++i) {
        const std::string& p = parts[i];
        if (p.empty())
            continue;
        const size_t eq = p.find('=');
        const std::string key = p.substr(0, eq);
        const std::string value = eq == std::string::npos ? "1" : p.substr(eq + 1);
        const auto [it, added] = modifiers.values_.emplace(key, value);
        if (!added) {
            if (error)
                *error = "modifier " + key + " is given twice (" + key + "=" + it->second + ", " + key + "=" + value
                         + ")";
            return false;
        }
    }
    return true;
}

std::string Modifiers::get(const std::string& key, const std::string& fallback) const
{
    auto it = values_.find(key);
    return it == values_.end() ? fallback : it->second;
}

bool Modifiers::getNumber(const std::string& key, double& value, std::string* error) const
{
    auto it = values_.find(key);
    if (it == values_.end())
        return true;
    const char* text = it->second.c_str();
    char* end = nullptr;
    const double parsed = std::strtod(text, &end);
    if (it->second.empty() || *end != '\0' || !std::isfinite(parsed)) {
        if (error)
            *error = "modifier " + key + "=" + it->second + " is not a number";
        return false;
    }
    value = parsed;
    return true;
}

bool Modifiers::getInt(const std::string& key, int& value, std::string* error) const
{
    double d = value;
    if (!getNumber(key, d, error))
        return false;
    if (d != std::floor(d) || std::abs(d) > 1e9) {
        if (error)
            *error = "modifier " + key + "=" + get(key) + " is not a whole number";
        return false;
    }
    value = int(d);
    return true;
}

namespace {

/// "at least 1", "at most 2", "in [0, 1]": the range [least, most], an end at the type's limit left open.
template <class T>
std::string rangeText(T least, T most)
{
    if (most == std::numeric_limits<T>::max())
        return OIIO::Strutil::fmt::format("at least {}", least);
    if (least == std::numeric_limits<T>::lowest())
        return OIIO::Strutil::fmt::format("at most {}", most);
    return OIIO::Strutil::fmt::format("in [{}, {}]", least, most);
}

/// value ← the key's value as read(parsed) reads it, when it lies in [least, most]; left alone when the key is
/// absent; false with *error naming the key and the range otherwise.
template <class T, class Read>
bool readInRange(const Modifiers& m, const std::string& key, T& value, T least, T most, std::string* error, Read read)
{
    if (!m.has(key))
        return true;
    T parsed = value;
    if (!read(parsed))
        return false;
    if (!(parsed >= least && parsed <= most)) {
        if (error)
            *error = "modifier " + key + "=" + m.get(key) + " must be " + rangeText(least, most);
        return false;
    }
    value = parsed;
    return true;
}

}  // namespace

bool Modifiers::getNumber(const std::string& key, double& value, double least, double most,
                          std::string* error) const
{
    return readInRange(*this, key, value, least, most, error,
                       [&](double& parsed) { return getNumber(key, parsed, error); });
}

bool Modifiers::getInt(const std::string& key, int& value, int least, int most, std::string* error) const
{
    return readInRange(*this, key, value, least, most, error, [&](int& parsed) { return getInt(key, parsed, error); });
}

bool Modifiers::getFlag(const std::string& key, bool& value, std::string* error) const
{
    if (!has(key))
        return true;
    const std::string text = get(key);
    const bool on = text == "1" || text == "true" || text == "on";
    if (!on && text != "0" && text != "false" && text != "off") {
        if (error)
            *error = "modifier " + key + "=" + text + " is not a flag: 1 (true, on) or 0 (false, off)";
        return false;
    }
    value = on;
    return true;
}

bool Modifiers::getChoice(const std::string& key, const std::vector<std::string>& choices, std::string& value,
                          std::string* error) const
{
    if (!has(key))
        return true;
    const std::string text = get(key);
    if (std::find(choices.begin(), choices.end(), text) == choices.end()) {
        if (error) {
            const std::vector<std::string> head(choices.begin(), choices.end() - (choices.empty() ? 0 : 1));
            *error = "modifier " + key + "=" + text + " is not "
                     + (head.empty() ? OIIO::Strutil::join(choices, "")
                                     : OIIO::Strutil::join(head, ", ") + " or " + choices.back());
        }
        return false;
    }
    value = text;
    return true;
}

bool Modifiers::getNumbers(const std::string& key, size_t count, std::vector<double>& values,
                           std::string* error) const
{
    if (!has(key))
        return true;
    const std::string text = get(key);
    std::vector<double> parsed;
    for (const std::string& item : OIIO::Strutil::splits(text, ",")) {
        char* end = nullptr;
        const double value = std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !std::isfinite(value)) {
            if (error)
                *error = key + "=" + text + ": '" + item + "' is not a number";
            return false;
        }
        parsed.push_back(value);
    }
    const bool fits = count ? parsed.size() == count : parsed.size() == 1 || parsed.size() == 3;
    if (!fits) {
        if (error)
            *error = key + "=" + text + (count ? " must be " + std::to_string(count) + " numbers" : " must be 1 or 3 numbers");
        return false;
    }
    values = parsed;
    return true;
}

bool Modifiers::getVector(const std::string& key, Imath::V3d& v, std::string* error) const
{
    std::vector<double> xyz{v.x, v.y, v.z};
    if (!getNumbers(key, 3, xyz, error))
        return false;
    v = Imath::V3d(xyz[0], xyz[1], xyz[2]);
    return true;
}

Session::Session(std::ostream& out_, std::ostream& err_) : out(out_), err(err_) {}

const ColorConfig* Session::colorConfig()
{
    if (!color) {
        std::string why;
        color = ColorConfig::load(colorConfigPath, &why);
        if (!color) {
            fail(why);
            return nullptr;
        }
    }
    return color.get();
}

namespace {

/// Length of the well-formed UTF-8 sequence at text[i] (a multi-byte character), 0 when there is none.
size_t utf8SequenceLength(const std::string& text, size_t i)
{
    const unsigned char lead = static_cast<unsigned char>(text[i]);
    size_t length = 0;
    if (lead >= 0xc2 && lead <= 0xdf)
        length = 2;
    else if (lead >= 0xe0 && lead <= 0xef)
        length = 3;
    else if (lead >= 0xf0 && lead <= 0xf4)
        length = 4;
    if (length == 0 || i + length > text.size())
        return 0;
    for (size_t k = 1; k < length; ++k)
        if ((static_cast<unsigned char>(text[i + k]) & 0xc0) != 0x80)
            return 0;
    return length;
}

/// `text` with control characters and bytes that are not UTF-8 written as \xNN: one line, whatever a damaged
/// file put in a library's message.
std::string printableLine(const std::string& text)
{
    std::string line;
    for (size_t i = 0; i < text.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        if (const size_t n = c >= 0x80 ? utf8SequenceLength(text, i) : 0) {
            line.append(text, i, n);
            i += n - 1;
        } else if (c >= 0x20 && c != 0x7f && c < 0x80)
            line += char(c);
        else
            line += OIIO::Strutil::fmt::format("\\x{:02x}", c);
    }
    return line;
}

}  // namespace

bool Session::fail(const std::string& message)
{
    if (error_.empty())
        error_ = printableLine(message);
    return false;
}

void Session::warn(const std::string& message)
{
    if (verbosity >= 1)
        err << "focustool: warning: " << printableLine(message) << "\n";
}

StackImage* Session::top(const std::string& command, size_t needed)
{
    if (stack.size() < needed) {
        fail(command + " needs " + std::to_string(needed) + " image" + (needed > 1 ? "s" : "")
             + " on the stack, but there " + (stack.size() == 1 ? "is " : "are ") + std::to_string(stack.size()));
        return nullptr;
    }
    return &stack.back();
}

bool Session::lensFor(const std::string& command, const StackImage& top, Lens& lens)
{
    lens = this->lens;
    if (lensGiven) {
        // What --lens left out comes from the header; what neither gives is refused, not a default.
        Lens header = this->lens;
        const std::vector<LensValue> headerLacks = applyHeaderCamera(top.buf->spec(), header);
        std::vector<std::string> missing;
        for (LensValue v : {LensValue::FocalLength, LensValue::FNumber, LensValue::FocusDistance}) {
            if (lensValuesGiven.count(v))
                continue;
            if (std::find(headerLacks.begin(), headerLacks.end(), v) != headerLacks.end()) {
                missing.push_back(describeLensValue(v) + ": give --lens:" + lensModifierFor(v) + "=…");
                continue;
            }
            if (v == LensValue::FocalLength)
                lens.focalLength_mm = header.focalLength_mm;
            else if (v == LensValue::FNumber)
                lens.fNumber = header.fNumber;
            else
                lens.focusDistance_mm = header.focusDistance_mm;
        }
        if (missing.empty())
            return true;
        return fail(command + ": the lens has no " + OIIO::Strutil::join(missing, "; no ") + " (nor has the header of "
                    + top.name + ")");
    }
    std::string why;
    if (lensFromHeader(top.buf->spec(), lens, &why))
        return true;
    return fail(command + " needs a lens: --lens:focal=…:fstop=…:focus=… or --camera with what is missing (" + top.name
                + ": " + why + ")");
}

const char* lensModifierFor(LensValue value)
{
    switch (value) {
    case LensValue::FocalLength: return "focal";
    case LensValue::FilmBack: return "sensor";
    case LensValue::FNumber: return "fstop";
    case LensValue::FocusDistance: return "focus";
    }
    return "";
}

std::function<void(float)> Session::progress(const std::string& label)
{
    if (verbosity < 1 || !isatty(STDERR_FILENO))
        return {};
    return [label, &e = err](float done) {
        const int width = 40;
        const int filled = std::clamp(int(done * width + 0.5f), 0, width);
        const std::string bar = label + " [" + std::string(size_t(filled), '#') + std::string(size_t(width - filled), ' ')
                                + "] " + std::to_string(int(done * 100.0f + 0.5f)) + "%";
        // Done: the bar is wiped, so the terminal shows what follows (a warning, the next command's bar) alone.
        e << "\r" << (done >= 1.0f ? std::string(bar.size(), ' ') + "\r" : bar) << std::flush;
    };
}

void Session::info(const std::string& line)
{
    if (verbosity >= 2)
        err << line << "\n";
}

CommandRegistry& CommandRegistry::global()
{
    static CommandRegistry registry;
    return registry;
}

void CommandRegistry::add(Command command)
{
    auto same = [&](const Command& c) { return c.name == command.name; };
    auto it = std::find_if(commands_.begin(), commands_.end(), same);
    if (it != commands_.end())
        *it = std::move(command);  // a later module overrides a built-in of the same name
    else
        commands_.push_back(std::move(command));
}

const Command* CommandRegistry::find(const std::string& name) const
{
    for (const auto& c : commands_)
        if (c.name == name)
            return &c;
    return nullptr;
}

namespace {

/// Why a plugin folder or file is not to be trusted, empty when it is: it must be owned by root or by the user
/// running focustool and writable by no one else, or another user could put code of theirs in our process.
std::string untrusted(const std::string& path)
{
    struct stat st {};
    if (stat(path.c_str(), &st) != 0)
        return std::string("cannot be examined: ") + std::strerror(errno);
    if (st.st_uid != 0 && st.st_uid != geteuid())
        return "is owned by another user (uid " + std::to_string(st.st_uid) + ")";
    if (st.st_mode & (S_IWGRP | S_IWOTH))
        return "is writable by its group or by others";
    return "";
}

}  // namespace

std::vector<std::string> loadPlugins(const std::string& searchPath, CommandRegistry& registry)
{
    std::vector<std::string> problems;
    for (const std::string& dir : OIIO::Strutil::splits(searchPath, ":")) {
        if (dir.empty())
            continue;
        if (dir[0] != '/') {  // it would name a different folder wherever focustool is started
            problems.push_back("skipping the FOCUS_PLUGIN_PATH entry '" + dir + "': not an absolute path");
            continue;
        }
        if (!OIIO::Filesystem::is_directory(dir))
            continue;
        if (const std::string why = untrusted(dir); !why.empty()) {
            problems.push_back("skipping the plugin folder " + dir + ": it " + why);
            continue;
        }
        std::vector<std::string> files;
        OIIO::Filesystem::get_directory_entries(dir, files, false, ".*\\.so$");
        std::sort(files.begin(), files.end());
        for (const std::string& file : files) {
            if (const std::string why = untrusted(file); !why.empty()) {
                problems.push_back("skipping the plugin " + file + ": it " + why);
                continue;
            }
            void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
            if (!handle) {
                problems.push_back("cannot load plugin " + file + ": " + dlerror());
                continue;
            }
            auto entry = reinterpret_cast<RegisterPluginFn>(dlsym(handle, kRegisterPluginSymbol));
            if (!entry) {
                problems.push_back("plugin " + file + " does not export " + kRegisterPluginSymbol);
                dlclose(handle);
                continue;
            }
            entry(registry);  // the module stays loaded: its commands' code lives in it
        }
    }
    return problems;
}

}  // namespace focus
