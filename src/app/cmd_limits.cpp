// Placeholder until this command lands; it registers nothing.
#include "app/commands.hpp"

namespace longjump::app {
void addLimitsCommands(CLI::App& /*app*/, const GlobalOptions& /*global*/) {}
}  // namespace longjump::app
