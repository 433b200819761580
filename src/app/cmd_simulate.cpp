// Placeholder until this command lands; it registers nothing.
#include "app/commands.hpp"

namespace longjump::app {
void addSimulateCommand(CLI::App& /*app*/, const GlobalOptions& /*global*/) {}
}  // namespace longjump::app
