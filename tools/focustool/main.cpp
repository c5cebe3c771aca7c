// focustool: an oiiotool-style image stack whose commands are the built-in ones of focus_cli (plugins/) and
// modules on FOCUS_PLUGIN_PATH. The command line itself is focus::runCommandLine; this file owns what is the
// process's: its signals, its heap and the plugins it loads.
#include "focus/cli/command.h"
#include "focus/cli/run.h"
#include "focus/image_io.h"
#include "tuned_heap.h"

#include <csignal>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace {

/// A farm's scheduler stops a job with SIGTERM (or SIGINT, SIGHUP, SIGQUIT, SIGUSR1): remove the output being
/// written, then end by the same signal so the caller still sees why.
void removeOutputAndStop(int signal)
{
    focus::removeUnfinishedOutput();
    std::signal(signal, SIG_DFL);
    std::raise(signal);
}

void installSignalHandlers()
{
    for (int signal : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1})
        std::signal(signal, removeOutputAndStop);
    // A file-size limit (ulimit -f, a quota) must make the write fail, which then removes its temporary file,
    // rather than kill the process halfway through it; and a reader that has gone (`focustool --stats … | head`)
    // must make printing fail, which runCommandLine reports, rather than kill it with no word.
    std::signal(SIGXFSZ, SIG_IGN);
    std::signal(SIGPIPE, SIG_IGN);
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
    auto& registry = focus::CommandRegistry::global();
    // Decided on the built-in commands alone, before any module is loaded: so a module runs its code in the
    // process that runs the line, once.
    if (runsWholeFramePass(argc, argv, registry))
        focus::reexecWithTunedHeap(const_cast<char* const*>(argv));
    const std::vector<std::string> args(argv + 1, argv + argc);
    // Modules run their code when loaded, so only a line that asks for a command no built-in provides (or for
    // the help, which lists them) loads them.
    const char* pluginPath = std::getenv("FOCUS_PLUGIN_PATH");
    if (pluginPath && focus::needsPlugins(args))
        for (const std::string& problem : focus::loadPlugins(pluginPath, registry))
            std::cerr << "focustool: warning: " << problem << "\n";
    return focus::runCommandLine(args, std::cout, std::cerr);
}
