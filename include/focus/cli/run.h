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

}  // namespace focus
