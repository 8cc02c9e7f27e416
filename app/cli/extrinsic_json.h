#pragma once
// The JSON and text descriptions of an extrinsic calibration, shared by `fit extrinsic` and
// `calibrate`.
#include "hm/core/extrinsic_calibration.h"

#include <QJsonObject>

namespace hmcli {

/// Offset, placement, chosen form and degree, residuals, cross-validation, profiles, warnings.
QJsonObject extrinsicCalibrationJson(const hm::ExtrinsicCalibration &calibration);

/// The human-readable summary on stdout: profile, placement, offset, residuals, warnings.
void printExtrinsicSummary(const hm::ExtrinsicCalibration &calibration);

} // namespace hmcli
