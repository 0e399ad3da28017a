// What gearvib and gearvib-fem share: the modal-status report, the command-line parse and the
// error channel.
#include <iostream>

#include "gearvib/lumped/read_scene.hpp"

#include "commands.hpp"

namespace gearvib::app {

bool report_modal_status(const lumped::ModalResult& modes, const std::string& where) {
  if (modes.status == lumped::ModalStatus::failed) {
    std::cerr << "gearvib: error: " << where << ": the modal solve failed: " << modes.message << "\n";
    return false;
  }
  if (modes.status == lumped::ModalStatus::inaccurate)
    std::cerr << "gearvib: warning: " << where << ": " << modes.message << "\n";
  return true;
}

int run_reporting_errors(const std::function<int()>& command) {
  try {
    return command();
  } catch (const io::InputError& e) {
    std::cerr << "gearvib: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "gearvib: internal error: " << e.what() << "\n";
    return kExitFailure;
  }
}

std::optional<int> parse_or_exit(CLI::App& app, int argc, char** argv, const std::string& usage_hint) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "gearvib: error: " << e.what() << "\n" << usage_hint << "\n";
    return kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace gearvib::app
