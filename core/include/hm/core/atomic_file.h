#pragma once

#include "hm/core/result.h"

#include <string>

namespace hm {

/// Writes bytes to a temporary file beside path, fsyncs it, and renames it over path: a crash, a
/// full disk or a missing permission leaves either the old file or the new one, never a mix
/// (rename within one folder is atomic on POSIX). The temporary file is removed on failure.
Status writeFileAtomically(const std::string &path, const std::string &bytes);

} // namespace hm
