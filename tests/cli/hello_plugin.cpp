// A command module of the kind users drop on FOCUS_PLUGIN_PATH: it exports focus_register_plugin.
#include "focus/cli/command.h"

#include <ostream>

extern "C" void focus_register_plugin(focus::CommandRegistry& registry)
{
    registry.add(focus::Command{
        "--hello", "", 0, "Say hello (a run-time plugin used by the tests)", {{"name", "whom to greet"}},
        [](focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>&) {
            s.out << "hello " << m.get("name", "world") << " (" << s.stack.size() << " on the stack)\n";
            return true;
        }});
}
