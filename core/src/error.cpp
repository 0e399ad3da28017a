#include "gearvib/core/error.hpp"

namespace gearvib::io {

void require(bool ok, const std::string& owner, const std::string& field, const std::string& value,
             const std::string& rule) {
  if (ok) return;
  const std::string key = owner + "::" + field;
  throw InputError(key + " = " + value + ": " + rule, key);
}

}  // namespace gearvib::io
