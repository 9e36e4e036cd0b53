// What the C API's two files (c_api.cpp for maps, c_api_atlas.cpp for atlases) share: the
// per-thread last error and the conversions to the C types. Private to runtime/src.
#pragma once

#include "eodm/eodm.h"
#include "eodm/eodm.hpp"

namespace eodm::detail {

// Leaves `message` for eodm_last_error() on this thread and returns `code`.
eodm_result failC(eodm_result code, const char* message) noexcept;
eodm_status toC(Status s);
eodm_hit hitToC(const Hit& h);

}  // namespace eodm::detail
