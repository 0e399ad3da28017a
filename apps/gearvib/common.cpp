// What gearvib and gearvib-fem share: the modal-status report, the scene-key flags, the
// command-line parse and the error channel.
#include <algorithm>
#include <cmath>
#include <iostream>

#include "gearvib/core/text.hpp"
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

namespace {

std::vector<std::string> option_names(const CLI::App& command) {
  std::vector<std::string> names;
  for (const CLI::Option* option : command.get_options()) {
    for (const auto& l : option->get_lnames()) names.push_back("--" + l);
    for (const auto& s : option->get_snames()) names.push_back("-" + s);
  }
  return names;
}

/// The parse error as the scene reader would put it: an unknown command or option by name,
/// with the nearest known one.
std::string explain(CLI::App& app, int argc, char** argv, const CLI::ParseError& e) {
  if (argc < 2) return e.what();
  const std::string first = argv[1];
  std::vector<std::string> commands;
  CLI::App* command = nullptr;
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    commands.push_back(sub->get_name());
    if (sub->get_name() == first) command = sub;
  }
  if (first.empty() || first[0] != '-') {
    if (!command) return "unknown command '" + io::printable(first) + "'" + io::did_you_mean(first, commands) +
                         "; the commands are " + [&] {
                           std::string list;
                           for (const auto& c : commands) list += (list.empty() ? "" : ", ") + c;
                           return list;
                         }();
  }
  const CLI::App& scope = command ? *command : app;
  const std::vector<std::string> known = option_names(scope);
  for (int k = command ? 2 : 1; k < argc; ++k) {
    std::string word = argv[k];
    if (word == "--") break;
    if (word.size() < 2 || word[0] != '-' || (word[1] >= '0' && word[1] <= '9') || word[1] == '.') continue;
    word = word.substr(0, word.find('='));
    if (std::find(known.begin(), known.end(), word) != known.end()) continue;
    return "unknown option '" + io::printable(word) + "'" + (command ? " of '" + command->get_name() + "'" : std::string()) +
           io::did_you_mean(word, known);
  }
  return e.what();
}

}  // namespace

CLI::Validator count_at_least_one(const std::string& meaning) {
  return CLI::Validator(
      [meaning](std::string& text) -> std::string {
        std::size_t used = 0;
        long long v = 0;
        try {
          v = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != text.size() || text.empty()) return "'" + io::printable(text) + "' is not a whole number";
        if (v < 1) return text + ": must be >= 1 (" + meaning + ")";
        return std::string();
      },
      "INT >= 1");
}

CLI::Validator number_rule(const std::string& rule, const std::function<bool(double)>& ok) {
  return CLI::Validator(
      [rule, ok](std::string& text) -> std::string {
        std::size_t used = 0;
        double v = 0.0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != text.size() || text.empty()) return "'" + io::printable(text) + "' is not a number";
        if (!std::isfinite(v) || !ok(v)) return text + ": " + rule;
        return std::string();
      },
      "NUMBER");
}

std::optional<int> parse_or_exit(CLI::App& app, int argc, char** argv, const std::string& usage_hint) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "gearvib: error: " << explain(app, argc, argv, e) << "\n" << usage_hint << "\n";
    return kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace gearvib::app
