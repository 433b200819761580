// Placeholder until this command lands; it registers nothing.
#include "app/commands.hpp"

namespace longjump::app {
void addBenchOcpCommand(CLI::App& /*bench*/, const GlobalOptions& /*global*/) {}
}  // namespace longjump::app
