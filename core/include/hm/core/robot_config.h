#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/nao_head.h"
#include "hm/core/result.h"

#include <array>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace hm {

/// The pitch profile of one camera (docs/extrinsic.md).
struct PitchProfile {
    enum class Form {
        /// The paper's form: ground distance from the camera's foot point D = P(t), with
        /// t = (alpha - centre_rad) / scale_rad and alpha the equivalent angle of the pixel:
        /// head pitch reading + nominal camera tilt + the pixel's angle below the optical axis.
        Polynomial,
        /// The servo correction: true camera pitch = reading + p(t), t = (reading - centre_rad) /
        /// scale_rad, applied to the nominal head chain with the neck raised by height_offset_mm;
        /// on the centre column this is alpha_true = alpha + p, D = h cot(alpha_true).
        AngleCorrection,
    };
    /// Highest degree a configuration may hold: beyond it the fit only follows noise.
    static constexpr int kMaxDegree = 8;
    Form form = Form::AngleCorrection;
    int degree = 0;
    double centre_rad = 0.0; ///< normalisation of the polynomial's argument
    double scale_rad = 1.0;
    std::vector<double> coefficients; ///< c0..c_degree (mm for Polynomial, rad for AngleCorrection)
    std::vector<double> std_errors;   ///< one per coefficient, same units
    /// The coefficients' covariance, its upper triangle row by row ((degree + 1)(degree + 2) / 2
    /// values, the units squared), or empty: the coefficients are correlated, strongly at the
    /// range's ends, where the standard errors alone overstate the profile's error several-fold.
    std::vector<double> covariance;
    double min_alpha_rad = 0.0; ///< valid range of the argument (reading or alpha) the fit saw
    double max_alpha_rad = 0.0;
    double height_offset_mm = 0.0; ///< AngleCorrection: true minus kinematic camera height
    double rms_residual_mm = 0.0;
    int points = 0;   ///< points used in the fit
    int outliers = 0; ///< points rejected
};

std::string toString(PitchProfile::Form form);
std::optional<PitchProfile::Form> pitchProfileFormFromString(const std::string &name);

/// A lens's fy as the extrinsic fit refined it (version 4): the pitch sweep's own view of fy
/// combined with the intrinsic fit's (ExtrinsicFit::lens_fy_px).
struct SweepFy {
    double fy_px = 0.0;
    double fy_std_px = 0.0;
};

/// A camera's lens calibration (docs/intrinsic.md).
struct LensCalibration {
    Intrinsics intrinsics; ///< as the intrinsic fit left them
    Distortion distortion;
    std::array<double, 4> intrinsics_std{0, 0, 0, 0}; ///< fx, fy, u0, v0 standard errors, px
    std::array<double, 3> k_u_std{0, 0, 0};
    std::array<double, 3> k_v_std{0, 0, 0};
    double rms_px = 0.0;
    int views = 0;
    /// Where present, pixels become angles with this fy instead of intrinsics.fy (inUse()). The
    /// extrinsic fit starts again from intrinsics.fy, so that fitting twice does not count the
    /// same sweep twice; a new intrinsic fit replaces the whole lens, and with it this.
    std::optional<SweepFy> sweep_fy;

    /// The intrinsics pixels become angles with: intrinsics, with sweep_fy's fy where present.
    Intrinsics inUse() const;
};

/// Everything calibrated for one camera. Each part is optional: a fit writes what it found.
/// A camera's mount roll beyond the nominal chain's (about its optical axis), from the
/// extrinsic fit. It turns the image about its centre: a pixel away from the centre column looks
/// sideways by up to ~0.4 degrees per degree of roll at the image's edges, and rows change height
/// towards the sides.
struct MountCorrection {
    double roll_rad = 0.0;
    double roll_std_rad = 0.0;
    /// The mount's tilt beyond the nominal (version 4), the part of the pitch profile's correction
    /// that turns the camera about its own centre rather than the neck (ExtrinsicFit::mount_tilt_rad).
    double tilt_rad = 0.0;
    double tilt_std_rad = 0.0;
};

struct CameraCalibration {
    std::optional<LensCalibration> lens;
    std::optional<PitchProfile> pitch_profile;
    std::optional<MountCorrection> mount; ///< version 2 on
};

/// Top/bottom offset (docs/extrinsic.md): reached head angles of the top camera minus those of the
/// bottom camera when both centre the same field point.
struct CameraOffset {
    double pitch_rad = 0.0;
    double yaw_rad = 0.0;
    double pitch_std_rad = 0.0;
    double yaw_std_rad = 0.0;
    int samples = 0;
};

/// Where the configuration came from: one entry per fit that wrote into it.
struct Provenance {
    std::string fit;           ///< "extrinsic", "intrinsic", "colour", ...
    std::string tool_version;  ///< hmanager version that wrote it
    std::string date_utc;      ///< ISO 8601, e.g. 2026-12-14T10:00:00Z
    std::vector<std::string> imageset_digests; ///< sha256 of each input set's manifest + frames
    std::map<std::string, double> figures;     ///< residuals and headline numbers, named with units
};

/// A reference to a file that travels with the configuration (the LUT, the landmark profiles).
struct FileReference {
    std::string path;   ///< relative to the configuration's folder on the robot
    std::string sha256; ///< of the file's bytes
};

/// The robot configuration XML (docs/config.md), one per robot. See docs/config.md.
struct RobotConfig {
    /// 2: a camera's mount roll (the `mount` element); 3: a pitch profile's `covariance`; 4: a
    /// lens's `sweep-fy`. Older files are read as before, and an element newer than its file's
    /// version is refused.
    static constexpr int kVersion = 4;
    std::string robot_id;
    CameraCalibration top;
    CameraCalibration bottom;
    std::optional<CameraOffset> offset;
    std::optional<Placement> calibration_placement; ///< refined placement of the extrinsic sweep
    std::optional<FileReference> lut;
    std::optional<FileReference> landmark_profiles;
    std::vector<Provenance> provenance;

    CameraCalibration &camera(CameraId id) { return id == CameraId::Top ? top : bottom; }
    const CameraCalibration &camera(CameraId id) const { return id == CameraId::Top ? top : bottom; }

    /// Parses and validates. Errors carry file and line; a newer version is refused whole.
    static Result<RobotConfig> read(const std::string &path);
    static Result<RobotConfig> parse(const std::string &xml, const std::string &source_name);
    /// Serialises deterministically (same config, same bytes).
    std::string toXml() const;
    /// The checks read() applies, on this in-memory configuration (non-finite numbers, a
    /// coefficient count other than degree + 1, ...). write() refuses what fails them, so that
    /// no file is written that read() would refuse.
    Status validate() const;
    /// Writes atomically: temporary file in the same folder, fsync, rename. A failure leaves the
    /// previous file intact.
    Status write(const std::string &path) const;
};

/// SHA-256 of bytes / of a file, lower-case hex.
std::string sha256Hex(const std::string &bytes);
Result<std::string> sha256File(const std::string &path);
/// Digest of an image set: sha256 over its manifest and every frame file, in manifest order.
Result<std::string> imageSetDigest(const std::string &dir);

/// imageSetDigest of each folder, hashed once however many fits of one run ask for it (a refit
/// writes a set's digest into its lens and its extrinsic provenance; hashing a 500-frame set
/// reads a quarter of a gigabyte). Failures are not kept. Safe to share between threads.
class ImageSetDigests
{
public:
    Result<std::string> of(const std::string &dir);

private:
    std::mutex m_mutex;
    std::map<std::string, std::string> m_digests;
};

} // namespace hm
