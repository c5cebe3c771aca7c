// focustool: an oiiotool-style image stack whose commands come from plugins/ (linked in, registered at
// start-up) and from modules on FOCUS_PLUGIN_PATH. It only parses and chains; the library does the work.
// Exit status: 0 done, 1 a command failed (bad input, bad value), 2 the command line does not parse. Every
// failure is one line on stderr naming the file and the problem; a signal is never the way out of a bad file.
#include "focus/cli/command.h"
#include "tuned_heap.h"
#include "focus/image_io.h"

#include <OpenImageIO/argparse.h>
#include <OpenImageIO/strutil.h>
#include <OpenImageIO/sysutil.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

namespace {

std::string helpWithModifiers(const focus::Command& c)
{
    std::string help = c.help;
    for (const auto& [key, what] : c.modifiers)
        help += "\n    :" + key + "= " + what;
    return help;
}

/// ArgParse's "-o %s:FILE" form: one %s per argument, named by the command's metavar words.
std::string argParseFormat(const focus::Command& c)
{
    const std::vector<std::string> names = OIIO::Strutil::splits(c.metavar, " ");
    std::string format = c.name;
    for (int i = 0; i < c.nargs; ++i)
        format += " %s:" + (size_t(i) < names.size() ? names[size_t(i)] : std::string("ARG"));
    return format;
}

/// Rejects modifiers a command does not declare, so a typo never silently does nothing.
bool checkModifiers(const focus::Command& c, const focus::Modifiers& m, focus::Session& session)
{
    for (const auto& [key, value] : m.values()) {
        bool known = false;
        for (const auto& declared : c.modifiers)
            known = known || declared.first == key;
        if (!known) {
            std::vector<std::string> names;
            for (const auto& declared : c.modifiers)
                names.push_back(declared.first);
            return session.fail(c.name + ": unknown modifier '" + key + "'"
                                + (names.empty() ? std::string(" (it takes none)")
                                                 : " (known: " + OIIO::Strutil::join(names, ", ") + ")"));
        }
    }
    return true;
}

void invoke(const focus::Command& c, OIIO::cspan<const char*> argv, focus::Session& session, OIIO::ArgParse& ap)
{
    if (!session.error().empty())
        return;
    std::string name;
    const focus::Modifiers mods = focus::Modifiers::parse(argv[0], &name);
    std::vector<std::string> args(argv.begin() + 1, argv.end());
    if (!checkModifiers(c, mods, session) || !c.run(session, mods, args))
        ap.abort();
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

/// A farm's scheduler stops a job with SIGTERM (or SIGINT, SIGHUP): remove the output being written, then end
/// by the same signal so the caller still sees why.
void removeOutputAndStop(int signal)
{
    focus::removeUnfinishedOutput();
    std::signal(signal, SIG_DFL);
    std::raise(signal);
}

void installSignalHandlers()
{
    for (int signal : {SIGINT, SIGTERM, SIGHUP})
        std::signal(signal, removeOutputAndStop);
    // A file-size limit (ulimit -f, a quota) must make the write fail, which then removes its temporary file,
    // rather than kill the process halfway through it.
    std::signal(SIGXFSZ, SIG_IGN);
}

/// Whether the command line names a command that passes over whole frames (Command::wholeFrame).
bool runsWholeFramePass(int argc, const char** argv, const focus::CommandRegistry& registry)
{
    for (int i = 1; i < argc; ++i) {
        const std::string word = argv[i];
        const focus::Command* command = registry.find(word.substr(0, word.find(':')));
        if (command && command->wholeFrame)
            return true;
    }
    return false;
}

}  // namespace

int main(int argc, const char** argv)
{
    installSignalHandlers();
    focus::Session session(std::cout, std::cerr);
    auto& registry = focus::CommandRegistry::global();
    const char* pluginPath = std::getenv("FOCUS_PLUGIN_PATH");
    const std::vector<std::string> pluginProblems =
        pluginPath ? focus::loadPlugins(pluginPath, registry) : std::vector<std::string>{};
    if (runsWholeFramePass(argc, argv, registry))  // before any warning: the run it starts prints them
        focus::reexecWithTunedHeap(const_cast<char* const*>(argv));
    for (const std::string& problem : pluginProblems)
        std::cerr << "focustool: warning: " << problem << "\n";

    OIIO::ArgParse ap;
    ap.intro("focustool -- a real camera's depth of field for rendered images\n"
             "Inputs push images on a stack; commands act on the top; -o writes it.")
        .usage("focustool [options] [INPUT] [--command[:key=value...] ARGS...] ... -o OUTPUT")
        .add_version(PROJECT_VERSION_STRING)
        .exit_on_error(false);
    ap.arg("filename").hidden().action([&](OIIO::cspan<const char*> argv) {
        const focus::Command* read = registry.find("-i");
        if (read && session.error().empty() && !read->run(session, focus::Modifiers{}, {argv[0]}))
            ap.abort();
    });
    ap.arg("-v").help("Verbose: print what each command does").action([&](OIIO::cspan<const char*>) { session.verbosity = 2; });
    ap.arg("-q").help("Quiet: only errors").action([&](OIIO::cspan<const char*>) { session.verbosity = 0; });
    // Set before any command runs, wherever it stands on the line.
    for (int i = 1; i < argc; ++i)
        session.stats = session.stats || std::string(argv[i]) == "--stats";
    ap.arg("--stats")
        .help("Print one JSON object per command that measures its work (--refocus: image_samples, lens_rays, "
              "seconds) on stdout")
        .action([](OIIO::cspan<const char*>) {});
    ap.arg("--threads %d:N").help("Threads to use (0 = all cores)").action([&](OIIO::cspan<const char*> a) {
        session.nthreads = OIIO::Strutil::stoi(a[1]);
    });
    ap.arg("--maxmem %s:SIZE")
        .help("Refuse inputs whose reading needs more memory than SIZE (e.g. 8G, 512M; default: half the "
              "physical memory)")
        .action([&](OIIO::cspan<const char*> a) {
            if (!parseMemorySize(a[1], session.maxMemory_bytes)) {
                session.fail(std::string("--maxmem ") + a[1] + " is not a size such as 8G, 512M or 1000000");
                ap.abort();
            }
        });
    for (const focus::Command& c : registry.commands())
        ap.arg(argParseFormat(c).c_str())
            .help(helpWithModifiers(c))
            .action([&](OIIO::cspan<const char*> a) { invoke(c, a, session, ap); });

    if (argc <= 1) {
        ap.print_help();
        return 0;
    }
    int parsed = 0;
    try {
        parsed = ap.parse_args(argc, argv);
    } catch (const std::bad_alloc&) {
        session.fail("out of memory: the machine could not supply the memory this command needed");
    } catch (const std::exception& e) {
        session.fail(std::string("internal error: ") + e.what());
    }
    if (!session.error().empty()) {
        std::cerr << "focustool: " << session.error() << "\n";
        return 1;
    }
    if (parsed < 0) {
        std::cerr << "focustool: " << ap.geterror() << " (see focustool --help)\n";
        return 2;
    }
    return 0;
}
