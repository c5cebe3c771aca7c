// The focustool command line: oiiotool's syntax parsed by OIIO's ArgParse, each command found in the registry
// and run on one Session. Exit status: 0 done, 1 a command failed (bad input, bad value), 2 the command line
// does not parse. Every failure is one line naming the file and the problem.
#include "focus/cli/run.h"
#include "focus/cli/command.h"

#include <OpenImageIO/argparse.h>
#include <OpenImageIO/strutil.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <new>
#include <ostream>

namespace focus {

namespace {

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

/// Rejects modifiers a command does not declare, so a typo never silently does nothing.
bool checkModifiers(const Command& c, const Modifiers& m, Session& session)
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

void invoke(const Command& c, OIIO::cspan<const char*> argv, Session& session, OIIO::ArgParse& ap)
{
    if (!session.error().empty())
        return;
    std::string name;
    const Modifiers mods = Modifiers::parse(argv[0], &name);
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

}  // namespace

int runCommandLine(const std::vector<std::string>& args, std::ostream& out, std::ostream& err)
{
    Session session(out, err);
    const CommandRegistry& registry = CommandRegistry::global();
    std::vector<const char*> argv{"focustool"};
    for (const std::string& a : args)
        argv.push_back(a.c_str());
    const int argc = int(argv.size());
    argv.push_back(nullptr);  // as a program's argv ends

    OIIO::ArgParse ap;
    ap.intro("focustool -- a real camera's depth of field for rendered images\n"
             "Inputs push images on a stack; commands act on the top; -o writes it.")
        .usage("focustool [options] [INPUT] [--command[:key=value...] ARGS...] ... -o OUTPUT")
        .add_version(PROJECT_VERSION_STRING)
        .exit_on_error(false);
    ap.arg("filename").hidden().action([&](OIIO::cspan<const char*> a) {
        const Command* read = registry.find("-i");
        if (read && session.error().empty() && !read->run(session, Modifiers{}, {a[0]}))
            ap.abort();
    });
    ap.arg("-v").help("Verbose: print what each command does").action([&](OIIO::cspan<const char*>) { session.verbosity = 2; });
    ap.arg("-q").help("Quiet: only errors").action([&](OIIO::cspan<const char*>) { session.verbosity = 0; });
    // Set before any command runs, wherever it stands on the line.
    for (const std::string& a : args)
        session.stats = session.stats || a == "--stats";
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
    for (const Command& c : registry.commands())
        ap.arg(argParseFormat(c).c_str())
            .help(helpWithModifiers(c))
            .action([&](OIIO::cspan<const char*> a) { invoke(c, a, session, ap); });

    if (argc <= 1) {
        ap.print_help();
        return 0;
    }
    int parsed = 0;
    try {
        parsed = ap.parse_args(argc, argv.data());
    } catch (const std::bad_alloc&) {
        session.fail("out of memory (--maxmem refuses inputs too large to read before reading them)");
    } catch (const std::exception& e) {
        session.fail(std::string("internal error: ") + e.what());
    }
    if (!session.error().empty()) {
        err << "focustool: " << session.error() << "\n";
        return 1;
    }
    if (parsed < 0) {
        err << "focustool: " << ap.geterror() << " (see focustool --help)\n";
        return 2;
    }
    return 0;
}

}  // namespace focus
