#pragma once
/// \file
/// How a numerical computation ended: the status both models' solvers return.

namespace gearvib {

/// `success`; `inaccurate` (results written, with a message saying which check failed);
/// `failed` (no usable result, with its reason).
enum class Status { success, inaccurate, failed };

/// `"success"`, `"inaccurate"` or `"failed"`.
const char* to_string(Status status);

}  // namespace gearvib
