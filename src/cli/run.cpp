// The focustool command line: oiiotool's syntax, parsed whole by OIIO's ArgParse into the commands it names
// (each with its modifiers and arguments) and the global options, checked, and only then run, in order, on one
// Session. So a line that does not parse, or names an unknown or repeated modifier, does no work and writes no
// file. A line with frame patterns (frame_sequence.h) or --frames runs once per frame, each frame on a Session
// of its own with every pattern and @FILE value replaced by the frame's. Exit status: 0 done, 1 a command (or a
// frame) failed, 2 the command line does not parse.
#include "focus/cli/run.h"
#include "focus/cli/command.h"
#include "focus/defocus.h"
#include "frame_sequence.h"

#include <OpenImageIO/argparse.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <new>
#include <optional>
#include <set>

namespace focus {

namespace {

/// Options that apply to the whole command line wherever they stand on it.
struct GlobalOptions {
    int verbosity = 1;                        ///< -q 0, -v 2
    bool stats = false;                       ///< --stats
    bool softwareAttributes = true;           ///< --nosoftwareattrib clears it
    std::optional<std::string> threads;       ///< --threads N, as given
    std::optional<std::string> maxmem;        ///< --maxmem SIZE, as given
    std::optional<std::string> frames;        ///< --frames LIST, as given
    std::optional<std::string> framePadding;  ///< --framepadding N, as given
    bool failFast = false;                    ///< --failfast: the first failed frame ends the sequence
    bool skipExisting = false;                ///< --skipexisting: frames whose outputs are up to date are not run
};

/// One command of the line as given, not yet run.
struct Invocation {
    const Command* command = nullptr;
    std::string word;  ///< "--defocus:psf=disc"; "-i" for a bare input
    std::vector<std::string> args;
};

/// What the line's global options set on every Session it runs.
struct SessionSettings {
    int verbosity = 1;
    bool stats = false;
    bool softwareAttributes = true;
    int nthreads = 0;
    uint64_t maxMemory_bytes = 0;
};

struct CommandLine {
    GlobalOptions options;
    SessionSettings settings;
    std::vector<Invocation> invocations;
    bool help = false;
    bool version = false;
};

/// The frames a line runs and what each frame's arguments are made from.
struct Sequence {
    std::vector<int> frames;                ///< empty: the line runs once, as it is
    int framePadding = 0;                   ///< --framepadding; 0: each pattern's own width
    std::map<std::string, FrameKeys> keys;  ///< the key files of @FILE modifier values, by path
};

std::string helpWithModifiers(const Command& c)
{
    std::string help = c.help;
    for (const auto& [key, what] : c.modifiers)
        help += "\n    :" + key + "= " + what;
    return help;
}

/// ArgParse's "-o %s:FILE" form: one %s per argument, named by the command's metavar words.
std::string argParseFormat(const Command& c)
{
    const std::vector<std::string> names = OIIO::Strutil::splits(c.metavar, " ");
    std::string format = c.name;
    for (int i = 0; i < c.nargs; ++i)
        format += " %s:" + (size_t(i) < names.size() ? names[size_t(i)] : std::string("ARG"));
    return format;
}

/// The invocation's modifiers; false with *error when one is not declared by its command (so a typo never
/// silently does nothing) or is given twice.
bool modifiersOf(const Invocation& invocation, Modifiers& modifiers, std::string* error)
{
    const Command& c = *invocation.command;
    std::string why;
    if (!Modifiers::parse(invocation.word, nullptr, modifiers, &why)) {
        *error = c.name + ": " + why;
        return false;
    }
    for (const auto& [key, value] : modifiers.values()) {
        bool known = false;
        for (const auto& declared : c.modifiers)
            known = known || declared.first == key;
        if (!known) {
            std::vector<std::string> names;
            for (const auto& declared : c.modifiers)
                names.push_back(declared.first);
            *error = c.name + ": unknown modifier '" + key + "'"
                     + (names.empty() ? std::string(" (it takes none)")
                                      : " (known: " + OIIO::Strutil::join(names, ", ") + ")");
            return false;
        }
    }
    return true;
}

/// "8G", "512M", "64K" (binary units) or plain bytes; false when `text` is not a size of at least a byte.
bool parseMemorySize(const std::string& text, uint64_t& bytes)
{
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    const std::string unit = OIIO::Strutil::lower(end);
    const std::string units = "bkmgt";  // powers of 1024
    const size_t power = unit.empty() ? 0 : unit.size() == 1 ? units.find(unit[0]) : std::string::npos;
    if (end == text.c_str() || power == std::string::npos)
        return false;
    const double total = value * std::pow(1024.0, double(power));
    if (!(total >= 1.0 && total < 0x1p63))
        return false;
    bytes = uint64_t(total);
    return true;
}

/// A thread count: a whole number from 0 (all cores) to kMostThreads, digits only.
constexpr int kMostThreads = 1024;

bool parseThreadCount(const std::string& text, int& threads)
{
    if (text.empty() || text.size() > 4 || text.find_first_not_of("0123456789") != std::string::npos)
        return false;
    threads = std::stoi(text);
    return threads <= kMostThreads;
}

/// settings ← options; false with *error naming the option and its value when one is not what it takes.
bool settingsOf(const GlobalOptions& options, SessionSettings& settings, std::string* error)
{
    settings.verbosity = options.verbosity;
    settings.stats = options.stats;
    settings.softwareAttributes = options.softwareAttributes;
    if (options.threads && !parseThreadCount(*options.threads, settings.nthreads)) {
        *error = "--threads " + *options.threads + " is not a number of threads (0 = all cores, at most "
                 + std::to_string(kMostThreads) + ")";
        return false;
    }
    if (options.maxmem && !parseMemorySize(*options.maxmem, settings.maxMemory_bytes)) {
        *error = "--maxmem " + *options.maxmem + " is not a size such as 8G, 512M or 1000000";
        return false;
    }
    return true;
}

/// ArgParse for focustool's line, its actions recording into `line`: the commands of `registry` and the
/// global options. `help` and `version` stop the parse, as they stop the tool.
void declareArguments(OIIO::ArgParse& ap, const CommandRegistry& registry, CommandLine& line, std::string& repeated)
{
    ap.intro("focustool -- a real camera's depth of field for rendered images\n"
             "Inputs push images on a stack; commands act on the top; -o writes it.")
        .usage("focustool [options] [INPUT] [--command[:key=value...] ARGS...] ... -o OUTPUT")
        .add_help(false)
        .exit_on_error(false);
    ap.arg("--help").help("Print help message").action([&](OIIO::cspan<const char*>) {
        line.help = true;
        ap.abort();
    });
    ap.arg("--version").help("Print version and exit").action([&](OIIO::cspan<const char*>) {
        line.version = true;
        ap.abort();
    });
    const Command* read = registry.find("-i");
    ap.arg("filename").hidden().action([&line, read](OIIO::cspan<const char*> a) {
        line.invocations.push_back({read, "-i", {a[0]}});
    });
    GlobalOptions& o = line.options;
    ap.arg("-v").help("Verbose: print what each command does").action([&o](OIIO::cspan<const char*>) { o.verbosity = 2; });
    ap.arg("-q").help("Quiet: only errors").action([&o](OIIO::cspan<const char*>) { o.verbosity = 0; });
    ap.arg("--stats")
        .help("Print one JSON object per command that measures its work (--refocus: image_samples, lens_rays, "
              "seconds) on stdout")
        .action([&o](OIIO::cspan<const char*>) { o.stats = true; });
    ap.arg("--nosoftwareattrib")
        .help("Do not write Software and the command line (ImageHistory) into the outputs' headers (as oiiotool)")
        .action([&o](OIIO::cspan<const char*>) { o.softwareAttributes = false; });
    auto once = [&repeated](std::optional<std::string>& value) {
        return [&value, &repeated](OIIO::cspan<const char*> a) {
            if (value && repeated.empty())
                repeated = std::string(a[0]) + " is given twice (" + *value + ", " + a[1] + ")";
            value = a[1];
        };
    };
    ap.arg("--threads %s:N").help("Threads to use (0 = all cores)").action(once(o.threads));
    ap.arg("--maxmem %s:SIZE")
        .help("Refuse inputs whose reading needs more memory than SIZE (e.g. 8G, 512M; default: half the "
              "physical memory)")
        .action(once(o.maxmem));
    ap.arg("--frames %s:LIST")
        .help("Run the line once per frame of LIST (1001-1100, 1-10x2, 1-3,7,10-20), each frame pattern (#, @, "
              "%0Nd) and @FILE value replaced by the frame's")
        .action(once(o.frames));
    ap.arg("--framepadding %s:N").help("Digits of a # or @ frame number (default 4 per #, 1 per @)").action(once(o.framePadding));
    ap.arg("--failfast").help("Stop a sequence at its first failed frame").action([&o](OIIO::cspan<const char*>) {
        o.failFast = true;
    });
    ap.arg("--skipexisting")
        .help("Leave the frames whose outputs exist and are newer than every input")
        .action([&o](OIIO::cspan<const char*>) { o.skipExisting = true; });
    for (const Command& c : registry.commands())
        ap.arg(argParseFormat(c).c_str())
            .help(helpWithModifiers(c))
            .action([&line, &c](OIIO::cspan<const char*> a) {
                line.invocations.push_back({&c, a[0], std::vector<std::string>(a.begin() + 1, a.end())});
            });
}

/// OIIO's ArgParse prints its help on std::cout; `out` gets it instead, and any failure to take it.
void printHelp(const OIIO::ArgParse& ap, std::ostream& out)
{
    if (&out == &std::cout) {
        ap.print_help();
        return;
    }
    std::streambuf* const cout = std::cout.rdbuf(out.rdbuf());  // rdbuf() clears the state: keep what printing set
    ap.print_help();
    const std::ios::iostate printed = std::cout.rdstate();
    std::cout.rdbuf(cout);
    out.setstate(printed);
}

/// What was printed on `out`, flushed: false with *error saying why when it could not be written (a reader
/// that has gone, a full disk), which would otherwise pass unnoticed.
bool flushed(std::ostream& out, std::string* error)
{
    if (out.good()) {
        errno = 0;
        out.flush();
    }
    if (out.good())
        return true;  // else errno is what the write that failed, now or before, met
    *error = std::string("the printed output cannot be written") + (errno ? ": " + std::string(std::strerror(errno)) : "");
    return false;
}

/// The words the user typed for `invocation`: a bare input is its file name alone.
std::vector<std::string> commandWords(const Invocation& invocation)
{
    std::vector<std::string> words;
    if (invocation.word != "-i" || invocation.args.empty())
        words.push_back(invocation.word);
    words.insert(words.end(), invocation.args.begin(), invocation.args.end());
    return words;
}

/// Runs the line's commands in order on a fresh Session; the first that fails ends it, its error printed after
/// `label` ("frame 1001: " in a sequence). Returns the exit status.
int runInvocations(const CommandLine& line, std::ostream& out, std::ostream& err, const std::string& label = "")
{
    Session session(out, err);
    session.softwareAttributes = line.settings.softwareAttributes;
    session.commandLine = "focustool";
    for (const Invocation& invocation : line.invocations)
        session.commandLine += " " + OIIO::Strutil::join(commandWords(invocation), " ");
    session.verbosity = line.settings.verbosity;
    session.stats = line.settings.stats;
    session.nthreads = line.settings.nthreads;
    session.maxMemory_bytes = line.settings.maxMemory_bytes;
    for (const Invocation& invocation : line.invocations) {
        Modifiers modifiers;
        std::string why;
        modifiersOf(invocation, modifiers, &why);  // checked before the line ran
        try {
            if (!invocation.command->run(session, modifiers, invocation.args))
                break;
        } catch (const std::bad_alloc&) {
            session.fail(invocation.command->name
                         + ": out of memory: the machine could not supply the memory this command needed");
        } catch (const std::exception& e) {
            session.fail(invocation.command->name + ": internal error: " + e.what());
        }
        if (!session.error().empty())
            break;
    }
    std::string unprinted;
    if (session.error().empty() && !flushed(out, &unprinted))
        session.fail(unprinted);
    if (session.error().empty())
        return 0;
    err << "focustool: " << label << session.error() << "\n";
    return 1;
}

/// `invocation` with rewrite(text, isModifierValue) applied to each of its arguments and each modifier value
/// of its word, where frame patterns and @FILE values stand.
template <class Rewrite>
Invocation rewritten(const Invocation& invocation, Rewrite rewrite)
{
    Invocation result = invocation;
    std::vector<std::string> parts = OIIO::Strutil::splits(invocation.word, ":");
    for (size_t i = 1; i < parts.size(); ++i)
        if (const size_t eq = parts[i].find('='); eq != std::string::npos)
            parts[i] = parts[i].substr(0, eq + 1) + rewrite(parts[i].substr(eq + 1), true);
    result.word = OIIO::Strutil::join(parts, ":");
    for (std::string& arg : result.args)
        arg = rewrite(arg, false);
    return result;
}

bool isKeyReference(const std::string& text, bool isModifierValue)
{
    return isModifierValue && OIIO::Strutil::starts_with(text, "@");
}

/// The frame patterns of a line, as sequenceOf() weighs them.
struct LinePatterns {
    std::vector<std::pair<std::string, FramePattern>> named;  ///< (argument, pattern) of those that list frames
    std::optional<std::pair<std::string, FramePattern>> firstInput;
    std::optional<std::string> first;  ///< the first argument holding a pattern
    std::set<std::string> keyFiles;
};

LinePatterns patternsOf(const CommandLine& line, int framePadding)
{
    LinePatterns found;
    for (const Invocation& invocation : line.invocations)
        rewritten(invocation, [&](const std::string& text, bool isModifierValue) {
            if (isKeyReference(text, isModifierValue)) {
                found.keyFiles.insert(text.substr(1));
            } else if (const std::optional<FramePattern> pattern = findFramePattern(text, framePadding)) {
                if (!found.first)
                    found.first = text;
                if (!pattern->frameList.empty())
                    found.named.emplace_back(text, *pattern);
                if (!found.firstInput && (isModifierValue || !invocation.command->writesFiles))
                    found.firstInput.emplace(text, *pattern);
            }
            return text;
        });
    return found;
}

/// frames ← the frames the names of the line list; all that list frames must list the same. False with
/// *error otherwise.
bool namedFrames(const LinePatterns& patterns, std::vector<int>& frames, std::string* error)
{
    for (const auto& [argument, pattern] : patterns.named) {
        std::vector<int> listed;
        if (!parseFrameList(pattern.frameList, listed, error)) {
            *error = argument + ": " + *error;
            return false;
        }
        if (!frames.empty() && listed != frames) {
            *error = patterns.named.front().first + " and " + argument + " list different frames";
            return false;
        }
        frames = listed;
    }
    return true;
}

/// sequence ← the frames the line runs: --frames (each among those its names list, if they list any), else the
/// frames its names list ("shot.1001-1100#.exr"), else those whose files its first input pattern names; and
/// its key files, read. No frames when the line has no pattern, no @FILE and no --frames. False with *error.
bool sequenceOf(const CommandLine& line, Sequence& sequence, std::string* error)
{
    const GlobalOptions& o = line.options;
    if (o.framePadding) {
        const std::string& n = *o.framePadding;
        if (n.size() != 1 || n[0] < '1' || n[0] > '9') {
            *error = "--framepadding " + n + " is not a number of digits from 1 to 9";
            return false;
        }
        sequence.framePadding = n[0] - '0';
    }
    const LinePatterns patterns = patternsOf(line, sequence.framePadding);
    std::vector<int> named;
    if (o.frames && !parseFrameList(*o.frames, sequence.frames, error)) {
        *error = "--" + *error;  // "--frames LIST: why"
        return false;
    }
    if (!namedFrames(patterns, named, error))
        return false;
    for (int frame : sequence.frames)
        if (!named.empty() && std::find(named.begin(), named.end(), frame) == named.end()) {
            *error = "--frames " + *o.frames + ": frame " + std::to_string(frame) + " is not among the frames "
                     + patterns.named.front().first + " lists";
            return false;
        }
    if (!o.frames && !named.empty())
        sequence.frames = named;
    else if (!o.frames && patterns.firstInput) {
        sequence.frames = framesOnDisk(patterns.firstInput->second);
        if (sequence.frames.empty()) {
            *error = patterns.firstInput->first + ": no file matches the frame pattern (give --frames LIST)";
            return false;
        }
    } else if (!o.frames && (patterns.first || !patterns.keyFiles.empty())) {
        *error = (patterns.first ? *patterns.first : "@" + *patterns.keyFiles.begin())
                 + " needs frames: --frames LIST, or an input whose name lists or matches them";
        return false;
    }
    for (const std::string& path : patterns.keyFiles)
        if (!sequence.keys[path].read(path, error))
            return false;
    return true;
}

/// The line of one frame: every frame pattern replaced by the frame's number, every @FILE by the file's value
/// at the frame.
CommandLine frameLine(const CommandLine& line, const Sequence& sequence, int frame)
{
    CommandLine frameOnly = line;
    for (Invocation& invocation : frameOnly.invocations)
        invocation = rewritten(invocation, [&](const std::string& text, bool isModifierValue) {
            if (isKeyReference(text, isModifierValue))
                return OIIO::Strutil::fmt::format("{}", sequence.keys.at(text.substr(1)).at(frame));
            const std::optional<FramePattern> pattern = findFramePattern(text, sequence.framePadding);
            return pattern ? pattern->at(frame) : text;
        });
    return frameOnly;
}

/// Whether every file the frame writes exists and is newer than every file it reads (its arguments and
/// modifier values that name files, and the key files); false for a frame that writes none.
bool outputsAreNewer(const CommandLine& frame, const Sequence& sequence)
{
    namespace fs = std::filesystem;
    std::vector<std::string> outputs, inputs;
    for (const auto& [path, keys] : sequence.keys)
        inputs.push_back(path);
    for (const Invocation& invocation : frame.invocations)
        rewritten(invocation, [&](const std::string& text, bool isModifierValue) {
            (invocation.command->writesFiles && !isModifierValue ? outputs : inputs).push_back(text);
            return text;
        });
    std::error_code ec;
    fs::file_time_type newestInput = fs::file_time_type::min();
    for (const std::string& path : inputs)
        if (fs::is_regular_file(path, ec))
            newestInput = std::max(newestInput, fs::last_write_time(path, ec));
    return !outputs.empty() && std::all_of(outputs.begin(), outputs.end(), [&](const std::string& path) {
        return fs::is_regular_file(path, ec) && fs::last_write_time(path, ec) > newestInput;
    });
}

/// Runs the line once per frame of the sequence, a line on stderr for each (unless -q), and a last one naming
/// the frames that failed. Returns 1 when any did.
int runFrames(const CommandLine& line, const Sequence& sequence, std::ostream& out, std::ostream& err)
{
    std::vector<int> failed;
    size_t run = 0;
    const bool progress = line.settings.verbosity >= 1;
    for (int frame : sequence.frames) {
        const std::string label = "frame " + std::to_string(frame);
        const CommandLine frameOnly = frameLine(line, sequence, frame);
        ++run;
        if (line.options.skipExisting && outputsAreNewer(frameOnly, sequence)) {
            if (progress)
                err << "focustool: " << label << " skipped: its outputs are newer than its inputs\n";
            continue;
        }
        const auto start = std::chrono::steady_clock::now();
        if (runInvocations(frameOnly, out, err, label + ": ") != 0) {
            failed.push_back(frame);
            if (line.options.failFast)
                break;
        } else if (progress) {
            const std::chrono::duration<double> seconds = std::chrono::steady_clock::now() - start;
            err << OIIO::Strutil::fmt::format("focustool: {} done in {:.2f} s\n", label, seconds.count());
        }
    }
    if (failed.empty())
        return 0;
    std::vector<std::string> names;
    for (int frame : failed)
        names.push_back(std::to_string(frame));
    const size_t notRun = sequence.frames.size() - run;
    err << "focustool: " << failed.size() << " of " << sequence.frames.size() << " frames failed: "
        << OIIO::Strutil::join(names, ", ")
        << (notRun ? "; --failfast left " + std::to_string(notRun) + " not run" : std::string()) << "\n";
    return 1;
}

/// line ← `args` parsed and checked, nothing run. Returns 0, or the exit status with *error the line to print.
int parseLine(const std::vector<std::string>& args, OIIO::ArgParse& ap, CommandLine& line, std::string& error)
{
    std::string repeated;
    declareArguments(ap, CommandRegistry::global(), line, repeated);
    std::vector<const char*> argv{"focustool"};
    for (const std::string& a : args)
        argv.push_back(a.c_str());
    const int argc = int(argv.size());
    argv.push_back(nullptr);  // as a program's argv ends
    if (ap.parse_args(argc, argv.data()) < 0) {
        error = ap.geterror() + " (see focustool --help)";
        return 2;
    }
    error = repeated;
    for (size_t i = 0; error.empty() && i < line.invocations.size(); ++i) {
        Modifiers modifiers;
        modifiersOf(line.invocations[i], modifiers, &error);
    }
    if (error.empty())
        settingsOf(line.options, line.settings, &error);
    return error.empty() ? 0 : 1;
}

}  // namespace

int runCommandLine(const std::vector<std::string>& args, std::ostream& out, std::ostream& err)
{
    CommandLine line;
    OIIO::ArgParse ap;
    std::string error;
    if (const int status = parseLine(args, ap, line, error)) {
        err << "focustool: " << error << "\n";
        return status;
    }
    if (args.empty() || line.help || line.version) {
        errno = 0;
        if (line.version)
            out << PROJECT_VERSION_STRING << "\nfft: " << fftEngineDescription() << "\n";
        else
            printHelp(ap, out);
        if (flushed(out, &error))
            return 0;
        err << "focustool: " << error << "\n";
        return 1;
    }
    Sequence sequence;
    if (!sequenceOf(line, sequence, &error)) {
        err << "focustool: " << error << "\n";
        return 1;
    }
    return sequence.frames.empty() ? runInvocations(line, out, err) : runFrames(line, sequence, out, err);
}

bool needsPlugins(const std::vector<std::string>& args)
{
    CommandLine line;
    OIIO::ArgParse ap;
    std::string error;
    const int status = parseLine(args, ap, line, error);
    return args.empty() || line.help || (status == 2 && OIIO::Strutil::starts_with(error, "Invalid option"));
}

std::vector<int> framesOf(const std::vector<std::string>& args, std::string* error)
{
    CommandLine line;
    OIIO::ArgParse ap;
    Sequence sequence;
    std::string why;
    if (parseLine(args, ap, line, why) == 0 && sequenceOf(line, sequence, &why))
        return sequence.frames;
    if (error)
        *error = why;
    return {};
}

}  // namespace focus
