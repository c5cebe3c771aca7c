// The focustool command line: oiiotool's syntax, parsed whole by OIIO's ArgParse into the commands it names
// (each with its modifiers and arguments) and the global options, checked, and only then run, in order, on one
// Session. So a line that does not parse, or names an unknown or repeated modifier, does no work and writes no
// file. Exit status: 0 done, 1 a command failed (bad input, bad value), 2 the command line does not parse.
#include "focus/cli/run.h"
#include "focus/cli/command.h"

#include <OpenImageIO/argparse.h>
#include <OpenImageIO/strutil.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <new>
#include <optional>

namespace focus {

namespace {

/// Options that apply to the whole command line wherever they stand on it.
struct GlobalOptions {
    int verbosity = 1;                   ///< -q 0, -v 2
    bool stats = false;                  ///< --stats
    std::optional<std::string> threads;  ///< --threads N, as given
    std::optional<std::string> maxmem;   ///< --maxmem SIZE, as given
};

/// One command of the line as given, not yet run.
struct Invocation {
    const Command* command = nullptr;
    std::string word;  ///< "--defocus:psf=disc"; "-i" for a bare input
    std::vector<std::string> args;
};

struct CommandLine {
    GlobalOptions options;
    std::vector<Invocation> invocations;
    bool help = false;
    bool version = false;
};

/// What the line's global options set on every Session it runs.
struct SessionSettings {
    int verbosity = 1;
    bool stats = false;
    int nthreads = 0;
    uint64_t maxMemory_bytes = 0;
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
    for (const Command& c : registry.commands())
        ap.arg(argParseFormat(c).c_str())
            .help(helpWithModifiers(c))
            .action([&line, &c](OIIO::cspan<const char*> a) {
                line.invocations.push_back({&c, a[0], std::vector<std::string>(a.begin() + 1, a.end())});
            });
}

/// OIIO's ArgParse prints its help on std::cout; `out` gets it instead.
void printHelp(const OIIO::ArgParse& ap, std::ostream& out)
{
    std::streambuf* const cout = std::cout.rdbuf(out.rdbuf());
    ap.print_help();
    std::cout.rdbuf(cout);
}

/// Runs the line's commands in order on a fresh Session; the first that fails ends it. Returns the exit status.
int runInvocations(const CommandLine& line, const SessionSettings& settings, std::ostream& out, std::ostream& err)
{
    Session session(out, err);
    session.verbosity = settings.verbosity;
    session.stats = settings.stats;
    session.nthreads = settings.nthreads;
    session.maxMemory_bytes = settings.maxMemory_bytes;
    for (const Invocation& invocation : line.invocations) {
        Modifiers modifiers;
        std::string why;
        modifiersOf(invocation, modifiers, &why);  // checked before the line ran
        try {
            if (!invocation.command->run(session, modifiers, invocation.args))
                break;
        } catch (const std::bad_alloc&) {
            session.fail(invocation.command->name + ": out of memory");
        } catch (const std::exception& e) {
            session.fail(invocation.command->name + ": internal error: " + e.what());
        }
        if (!session.error().empty())
            break;
    }
    if (session.error().empty())
        return 0;
    err << "focustool: " << session.error() << "\n";
    return 1;
}

}  // namespace

int runCommandLine(const std::vector<std::string>& args, std::ostream& out, std::ostream& err)
{
    CommandLine line;
    std::string repeated;
    OIIO::ArgParse ap;
    declareArguments(ap, CommandRegistry::global(), line, repeated);
    if (args.empty()) {
        printHelp(ap, out);
        return 0;
    }
    std::vector<const char*> argv{"focustool"};
    for (const std::string& a : args)
        argv.push_back(a.c_str());
    const int argc = int(argv.size());
    argv.push_back(nullptr);  // as a program's argv ends
    if (ap.parse_args(argc, argv.data()) < 0) {
        err << "focustool: " << ap.geterror() << " (see focustool --help)\n";
        return 2;
    }
    if (line.help) {
        printHelp(ap, out);
        return 0;
    }
    if (line.version) {
        out << PROJECT_VERSION_STRING << "\n";
        return 0;
    }
    SessionSettings settings;
    std::string why = repeated;
    for (size_t i = 0; why.empty() && i < line.invocations.size(); ++i) {
        Modifiers modifiers;
        modifiersOf(line.invocations[i], modifiers, &why);
    }
    if (why.empty() && settingsOf(line.options, settings, &why))
        return runInvocations(line, settings, out, err);
    err << "focustool: " << why << "\n";
    return 1;
}

}  // namespace focus
