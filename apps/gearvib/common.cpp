// What gearvib and gearvib-fem share: the modal-status report, the scene-key flags, the
// command-line parse and the error channel.
#include <iostream>

#include "gearvib/lumped/read_scene.hpp"

#include "commands.hpp"

namespace gearvib::app {

bool report_modal_status(const lumped::ModalResult& modes, const std::string& where) {
  if (modes.status == gearvib::Status::failed) {
    std::cerr << "gearvib: error: " << where << ": the modal solve failed: " << modes.message << "\n";
    return false;
  }
  if (modes.status == gearvib::Status::inaccurate)
    std::cerr << "gearvib: warning: " << where << ": " << modes.message << "\n";
  return true;
}

std::string with_flag(const io::InputError& error, const std::map<std::string, std::string>& flag_of) {
  const std::string text = error.what();
  const auto flag = flag_of.find(error.key_path());
  if (flag == flag_of.end() || text.rfind(error.key_path(), 0) != 0) return text;
  return flag->second + text.substr(error.key_path().size());
}

std::pair<lumped::SceneKey, std::string> scene_key_and_value(const lumped::Scene& scene, const std::string& option,
                                                             const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw io::InputError(option + " " + text + ": expected PATH=VALUE");
  try {
    return {lumped::scene_key(scene, text.substr(0, eq)), text.substr(eq + 1)};
  } catch (const std::invalid_argument& e) {
    throw io::InputError(option + " " + e.what());
  }
}

double number_of(const std::string& option, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  throw io::InputError(option + " " + text + ": not a number");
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
