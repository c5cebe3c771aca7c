// The plugin interface of focustool: a command's name, help, modifiers and run(session). Both focustool and
// every command module include only this, so a plugin never reaches into the tool's own files.
#pragma once
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "focus/camera.h"
#include "focus/color.h"
#include "focus/image_io.h"
#include "focus/lens.h"
#include "focus/volume_camera.h"

namespace focus {

struct Scene;

/// The `:key=value:key=value` part of `--cmd:key=value:key=value`.
class Modifiers {
public:
    /// Splits an argument such as "--defocus:psf=lommel:supersample=2" into its command ("--defocus") and
    /// modifiers. A key without '=' gets the value "1".
    static Modifiers parse(const std::string& argument, std::string* command);
    /// As above into `modifiers`; false with *error naming the key when one is given twice, which is as
    /// surely a mistake as an unknown key.
    static bool parse(const std::string& argument, std::string* command, Modifiers& modifiers, std::string* error);

    bool has(const std::string& key) const { return values_.count(key) != 0; }
    std::string get(const std::string& key, const std::string& fallback = "") const;
    /// The value as a number; false with *error naming the key when it is not one.
    bool getNumber(const std::string& key, double& value, std::string* error) const;
    bool getInt(const std::string& key, int& value, std::string* error) const;
    /// As getNumber() and getInt(), and within [least, most]; false with *error naming the key and the range.
    bool getNumber(const std::string& key, double& value, double least, double most, std::string* error) const;
    bool getInt(const std::string& key, int& value, int least, int most, std::string* error) const;
    /// value ← true for 1, true or on, false for 0, false or off (left alone when the key is absent; a key
    /// without '=' is 1); false with *error naming the key for anything else.
    bool getFlag(const std::string& key, bool& value, std::string* error) const;
    /// value ← the key's value when it is one of `choices` (left alone when absent); false with *error naming
    /// the key and the choices otherwise.
    bool getChoice(const std::string& key, const std::vector<std::string>& choices, std::string& value,
                   std::string* error) const;
    /// values ← the comma-separated numbers of `key` (left alone when it is absent): exactly `count` of them,
    /// or with count 0 one or three (a grey or an RGB colour); false with *error naming the key otherwise.
    bool getNumbers(const std::string& key, size_t count, std::vector<double>& values, std::string* error) const;
    /// v ← the three numbers "x,y,z" of `key`, left alone when it is absent.
    bool getVector(const std::string& key, Imath::V3d& v, std::string* error) const;
    const std::map<std::string, std::string>& values() const { return values_; }

private:
    std::map<std::string, std::string> values_;
};

/// One image on the stack and where it came from.
struct StackImage {
    std::shared_ptr<OIIO::ImageBuf> buf;
    std::string name;         ///< the file it was read from, or the command that made it
    ChannelTypes fileTypes;   ///< the types its file stored its channels in, which -o keeps (none: made here)
};

/// State shared by the commands of one command line.
class Session {
public:
    Session(std::ostream& out, std::ostream& err);

    std::vector<StackImage> stack;
    Lens lens;
    bool lensGiven = false;
    /// The lens values --lens or --camera gave (a modifier, or the header --camera read): a refocus takes the
    /// others from its image's header, and refuses, naming them, where that lacks them too — never a default.
    std::set<LensValue> lensValuesGiven;
    std::optional<VolumeCamera> camera;        ///< --camera's pose and film, for the commands that render
    std::shared_ptr<const Scene> scene;        ///< --scene's, for the --render commands after it
    std::shared_ptr<const ColorConfig> color;  ///< loaded lazily by colorConfig()
    std::string colorConfigPath;               ///< --colorconfig; empty = $OCIO or the shipped config
    std::string inputColorSpace;               ///< --iscolorspace: for the next input, then cleared
    std::string outputColorSpace;              ///< --tocolorspace: for the next output, then cleared
    std::string commandLine;                   ///< "focustool …" as this line (frame) runs: -o's ImageHistory
    bool softwareAttributes = true;            ///< -o writes Software and ImageHistory (--nosoftwareattrib: not)
    int verbosity = 1;                         ///< 0 = -q, 1 = normal, 2 = -v
    int nthreads = 0;
    bool stats = false;                        ///< --stats: commands print what their work measured as JSON on `out`
    uint64_t maxMemory_bytes = 0;              ///< --maxmem: what reading an input may take; 0 = defaultMaxMemory_bytes()
    std::ostream& out;
    std::ostream& err;

    /// The colour config, loaded on first use; nullptr after reporting the error.
    const ColorConfig* colorConfig();
    /// Records a one-line error for the command line to print and returns false. Characters that are not
    /// printable (a damaged file's channel names, a library's line breaks) are escaped, so it stays one line.
    bool fail(const std::string& message);
    /// Prints a one-line "focustool: warning: …" on `err`, unless -q.
    void warn(const std::string& message);
    const std::string& error() const { return error_; }
    /// The top image, or nullptr after fail() when the stack holds fewer than `needed` images.
    StackImage* top(const std::string& command, size_t needed = 1);
    /// `lens` ← --lens (or --camera) when given, else the lens in `top`'s header; false after fail() naming
    /// `command`, `top` and every value the header lacks.
    bool lensFor(const std::string& command, const StackImage& top, Lens& lens);
    /// A progress callback drawing a bar on stderr when it is a terminal and not -q; empty otherwise.
    std::function<void(float)> progress(const std::string& label);
    void info(const std::string& line);  ///< printed on `err` when verbosity ≥ 2

private:
    std::string error_;
};

/// The widest or tallest image a command makes (width=, height=, res=).
constexpr int kMostImageSide_px = 65536;

/// --lens's modifier for the value: "focal", "sensor", "fstop", "focus".
const char* lensModifierFor(LensValue value);

/// A focustool command, registered by a module in plugins/.
struct Command {
    using Run = std::function<bool(Session&, const Modifiers&, const std::vector<std::string>& args)>;
    std::string name;        ///< "--defocus", "-o"
    std::string metavar;     ///< names of the arguments it takes, "" or "FILE"
    int nargs = 0;           ///< arguments after the command
    std::string help;        ///< one line
    std::vector<std::pair<std::string, std::string>> modifiers;  ///< key, help; others are rejected
    Run run;
    /// A pass over whole frames (defocus, refocus, render…): focustool then runs with glibc's heap tuned
    /// (tuned_heap.h), which such a pass's hundreds of MB repay, where a --lensinfo would only pay the restart.
    bool wholeFrame = false;
    /// Its arguments are files it writes (-o, --makefog), not inputs: what --skipexisting compares.
    bool writesFiles = false;
};

class CommandRegistry {
public:
    static CommandRegistry& global();
    void add(Command command);
    const Command* find(const std::string& name) const;
    const std::vector<Command>& commands() const { return commands_; }

private:
    std::vector<Command> commands_;
};

/// Registers a command at start-up: `static focus::CommandRegistrar reg{Command{...}};` in a plugin's .cpp.
struct CommandRegistrar {
    explicit CommandRegistrar(Command command) { CommandRegistry::global().add(std::move(command)); }
};

/// The entry point a run-time module found on FOCUS_PLUGIN_PATH exports: extern "C", adds its commands.
using RegisterPluginFn = void (*)(CommandRegistry&);
constexpr const char* kRegisterPluginSymbol = "focus_register_plugin";

/// Loads every *.so in the ':'-separated folders of `searchPath`; returns the one-line problems it met. Skips
/// (each a problem) relative entries, and folders and files that are writable by their group or by others or
/// owned by neither root nor the user running it.
std::vector<std::string> loadPlugins(const std::string& searchPath, CommandRegistry& registry);

}  // namespace focus
