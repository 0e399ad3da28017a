#include "gearvib/core/status.hpp"

namespace gearvib {

const char* to_string(Status status) {
  switch (status) {
    case Status::success: return "success";
    case Status::inaccurate: return "inaccurate";
    case Status::failed: return "failed";
  }
  return "failed";
}

}  // namespace gearvib
