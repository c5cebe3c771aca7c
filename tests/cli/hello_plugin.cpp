// A command module of the kind users drop on FOCUS_PLUGIN_PATH: it exports focus_register_plugin. Each time it is
// loaded it appends a line to the file FOCUS_TEST_PLUGIN_LOG names, if any, so a test can count the loads.
#include "focus/cli/command.h"

#include <cstdio>
#include <cstdlib>
#include <ostream>

namespace {

struct LoadLog {
    LoadLog()
    {
        if (const char* path = std::getenv("FOCUS_TEST_PLUGIN_LOG"))
            if (FILE* log = std::fopen(path, "a")) {
                std::fputs("loaded\n", log);
                std::fclose(log);
            }
    }
} loadLog;

}  // namespace

extern "C" void focus_register_plugin(focus::CommandRegistry& registry)
{
    registry.add(focus::Command{
        "--hello", "", 0, "Say hello (a run-time plugin used by the tests)", {{"name", "whom to greet"}},
        [](focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>&) {
            s.out << "hello " << m.get("name", "world") << " (" << s.stack.size() << " on the stack)\n";
            return true;
        }});
}
