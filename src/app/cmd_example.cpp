// Placeholder until this command lands; it registers nothing.
#include "app/commands.hpp"

namespace longjump::app {
void addExampleCommand(CLI::App& /*app*/, const GlobalOptions& /*global*/) {}
}  // namespace longjump::app
