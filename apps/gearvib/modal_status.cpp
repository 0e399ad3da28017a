// report_modal_status(): shared by gearvib and gearvib-fem.
#include <iostream>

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

}  // namespace gearvib::app
