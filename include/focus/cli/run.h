// The focustool command line as a library call, so a host (a Python module, a farm's worker) runs exactly what
// the tool runs, in its own process, with every built-in command registered.
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

namespace focus {

/// Runs one focustool command line: `args` is what follows the program's name (oiiotool's syntax, as
/// `focustool --help` prints it). What commands print goes to `out`, errors and warnings to `err`, each a line.
/// Returns focustool's exit status: 0 done, 1 a command failed (bad input, bad value), 2 the command line does
/// not parse. Plugins on FOCUS_PLUGIN_PATH are the caller's to load (focus::loadPlugins) before the call.
int runCommandLine(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// Whether the line needs the modules on FOCUS_PLUGIN_PATH: it names a command no registered command provides,
/// or asks for the help (which lists every command), or is empty (which prints the help).
bool needsPlugins(const std::vector<std::string>& args);

/// The frames runCommandLine(args) would run, in order: --frames, else those its file names list
/// ("shot.1001-1100#.exr"), else those whose files its first input pattern names. Empty when the line has no
/// frame pattern, no @FILE value and no --frames (it runs once), and, with *error set, when it does not parse
/// or its frames cannot be told. A farm splits them and runs each chunk with `--frames a-b` added.
std::vector<int> framesOf(const std::vector<std::string>& args, std::string* error);

}  // namespace focus
