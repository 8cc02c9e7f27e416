#pragma once

#include "hm/core/config_compare.h"
#include "hm/core/refit.h"

#include <optional>
#include <string>

namespace hm {

struct ReportOptions {
    /// A previous configuration of the same robot: the report shows which values moved and by how
    /// much against their uncertainty.
    std::optional<RobotConfig> against;
    std::string against_name;
    double moved_threshold = 3.0; ///< in combined standard errors
};

/// A self-contained HTML page (plots embedded as PNG data) for one set of a batch: status and
/// failure reason, the paper's figures (pitch profile and its error per camera, the distortion
/// picture and residuals by radius per lens, the Fig. 7 distance table), every estimate with its
/// standard error, residuals, warnings, and the comparison with `against`.
std::string refitReportHtml(const SetRefit &result, const ReportOptions &options = {});

/// RFC 4648 base64 of bytes (for data: URIs).
std::string base64Encode(const unsigned char *data, std::size_t size);

/// Escapes &, <, >, " for HTML text and attributes.
std::string htmlEscape(const std::string &text);

} // namespace hm
