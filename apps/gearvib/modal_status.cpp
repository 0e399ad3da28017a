// What gearvib and gearvib-fem share: the modal-status report and the error channel.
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

}  // namespace gearvib::app
