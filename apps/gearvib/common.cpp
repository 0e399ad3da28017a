// What gearvib and gearvib-fem share: the modal-status report, the scene-key flags, the
// command-line parse and the error channel.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <variant>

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
  if (eq == std::string::npos) throw io::InputError(option + ": " + io::printable(text) + ": expected PATH=VALUE");
  try {
    return {lumped::scene_key(scene, text.substr(0, eq)), text.substr(eq + 1)};
  } catch (const std::invalid_argument& e) {
    throw io::InputError(option + ": " + e.what());
  }
}

lumped::Scene load_scene(const std::string& path, io::SceneContent content) {
  lumped::Scene scene = io::read_scene(path, content);
  for (const auto& w : scene.warnings) std::cerr << "gearvib: warning: " << w << "\n";
  return scene;
}

void apply_sets(lumped::Scene& scene, const std::vector<std::string>& sets) {
  for (const auto& set : sets) {
    auto [key, value] = scene_key_and_value(scene, "--set", set);
    try {
      key.set(scene, number_of("--set", value));
    } catch (const io::InputError&) {
      throw io::InputError("--set: " + io::printable(set) + ": not a number");
    } catch (const std::invalid_argument& e) {
      throw io::InputError(std::string("--set: ") + io::printable(set) + ": " + e.what());
    }
  }
  if (sets.empty()) return;
  if (const auto issue = lumped::first_validation_issue(scene)) throw io::InputError("--set: " + issue->sentence, "--set");
}

io::InputError flag_error(const io::InputError& e, const std::map<std::string, std::string>& flag_of,
                          const std::string& context) {
  const std::string text = e.what();
  const std::string& key = e.key_path();
  const auto name = flag_of.find(key);
  const std::string flag = name != flag_of.end() ? name->second : key.rfind("--", 0) == 0 ? key : std::string();
  const std::string head = key + " = ";
  if (flag.empty() || key.empty() || text.rfind(head, 0) != 0)
    return io::InputError(context.empty() ? text : context + ": " + text, key);
  // "key = value: rule" → "--flag: value: rule"
  return io::InputError(flag + ": " + text.substr(head.size()) + (context.empty() ? "" : " (" + context + ")"), flag);
}

void say_wrote(const std::string& command, const std::string& path, bool quiet) {
  if (!quiet && !path.empty() && path != "-") std::cerr << "gearvib " << command << ": wrote " << path << "\n";
}

double number_of(const std::string& option, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  throw io::InputError(option + ": " + io::printable(text) + ": not a number");
}

std::pair<double, double> band_of(const std::string& flag, const std::string& text, double lowest) {
  const auto colon = text.find(':');
  const auto number = [&](const std::string& part) {
    std::size_t used = 0;
    double v = std::numeric_limits<double>::quiet_NaN();
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size() || !std::isfinite(v))
      throw io::InputError(flag + ": " + io::printable(text) + ": expected FROM:TO or TO, in Hz");
    return v;
  };
  const double from = colon == std::string::npos ? lowest : number(text.substr(0, colon));
  const double to = number(colon == std::string::npos ? text : text.substr(colon + 1));
  if (!(from >= 0.0) || !(to > from))
    throw io::InputError(flag + ": " + io::printable(text) + ": need 0 <= FROM < TO (Hz)");
  return {from, to};
}

int run_reporting_errors(const std::function<int()>& command) {
  try {
    return command();
  } catch (const io::InputError& e) {
    // one line per error: a scene reports every error of its file at once
    std::istringstream lines(e.what());
    for (std::string line; std::getline(lines, line);) std::cerr << "gearvib: error: " << line << "\n";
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

namespace {

/// A whole number from a flag's text, or the sentence that says it is none.
std::variant<long long, std::string> whole_number(const std::string& text) {
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty()) return io::printable(text) + ": not a whole number";
  return v;
}

/// A validator of whole numbers that `ok` accepts, with `rule` after the value where it refuses.
CLI::Validator whole_number_rule(const std::function<bool(long long)>& ok, const std::string& rule, const std::string& name) {
  return CLI::Validator(
      [ok, rule](std::string& text) -> std::string {
        const auto v = whole_number(text);
        if (const auto* error = std::get_if<std::string>(&v)) return *error;
        return ok(std::get<long long>(v)) ? std::string() : text + ": " + rule;
      },
      name);
}

}  // namespace

CLI::Validator count_at_least_one(const std::string& meaning) {
  return whole_number_rule([](long long v) { return v >= 1; }, "must be >= 1 (" + meaning + ")", "INT >= 1");
}

CLI::Validator whole_number_in(long long lo, long long hi) {
  const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
  return whole_number_rule([lo, hi](long long v) { return v >= lo && v <= hi; }, "must lie in " + range, "INT in " + range);
}

CLI::Validator one_of(const std::vector<std::string>& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  return CLI::Validator(
      [names, list](std::string& text) -> std::string {
        if (std::find(names.begin(), names.end(), text) != names.end()) return std::string();
        const bool word = !text.empty() && std::isalpha(static_cast<unsigned char>(text[0]));
        return io::printable(text) + ": must be one of " + list + (word ? io::did_you_mean(text, names) : std::string());
      },
      "one of " + list);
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
        if (used != text.size() || text.empty()) return io::printable(text) + ": not a number";
        if (!std::isfinite(v) || !ok(v)) return text + ": " + rule;
        return std::string();
      },
      "NUMBER");
}

std::optional<int> parse_or_exit(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string command;
    if (argc >= 2)
      for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
        if (sub->get_name() == argv[1]) command = sub->get_name() + " ";
    std::cerr << "gearvib: error: " << explain(app, argc, argv, e) << "\nRun 'gearvib " << command << "--help' for usage.\n";
    return kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace gearvib::app
