#include "gearvib/core/error.hpp"

namespace gearvib::io {

void require(bool ok, const std::string& owner, const std::string& field, const std::string& value,
             const std::string& rule) {
  if (ok) return;
  const std::string key = owner + "::" + field;
  throw InputError(key + " = " + value + ": " + rule, key);
}

std::string with_flag(const InputError& error, const std::map<std::string, std::string>& name_of) {
  const std::string text = error.what();
  const auto name = name_of.find(error.key_path());
  if (name == name_of.end() || text.rfind(error.key_path(), 0) != 0) return text;
  return name->second + text.substr(error.key_path().size());
}

}  // namespace gearvib::io
