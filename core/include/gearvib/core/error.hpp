#pragma once
/// \file
/// The one exception for bad user input (a scene, a mesh file, a flag, an options struct).

#include <map>
#include <stdexcept>
#include <string>

namespace gearvib::io {

/// Bad user input. Its text is one line per error (a scene reports all of its errors, at most
/// 20) that names the file, the line where known, the key path, the value and the violated
/// rule; key_path() is the (first) key alone (`mesh[2].pressure_angle`,
/// `SolveOptions::modes`) where one is known, else "".
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message, std::string key_path = {})
      : std::runtime_error(message), key_path_(std::move(key_path)) {}
  const std::string& key_path() const noexcept { return key_path_; }

 private:
  std::string key_path_;
};

/// Throws InputError "`owner`::`field` = `value`: `rule`" (key path `owner`::`field`) unless
/// `ok`: the check an options struct's validate() makes of each of its fields.
void require(bool ok, const std::string& owner, const std::string& field, const std::string& value,
             const std::string& rule);

/// The message of `error` with its key path (an options field, `SweepOptions::damping`) replaced
/// by the name that sets it, from `name_of` (key path → a flag such as `--damping`, or a Python
/// keyword): the message as it is otherwise.
std::string with_flag(const InputError& error, const std::map<std::string, std::string>& name_of);

}  // namespace gearvib::io
