#include "hm/core/robot_config.h"

#include "hm/core/atomic_file.h"
#include "hm/core/imageset.h"

#include "xml_util.h"

#include <openssl/evp.h>
#include <tinyxml2.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <new>
#include <sstream>
#include <utility>

namespace fs = std::filesystem;

namespace hm {

namespace {

using tinyxml2::XMLElement;
using xml::ElementReader;
using xml::formatDouble;
using xml::lineOf;

constexpr const char *kRootName = "hmanager-config";
constexpr std::uintmax_t kMaxConfigBytes = 1u << 20;
constexpr const char *kManifestName = "manifest.xml";
/// Source name of the XML validate() generates; it shows up in its messages.
constexpr const char *kGeneratedSource = "generated XML";

constexpr const char *kKuNames[3] = {"k1u", "k2u", "k3u"};
constexpr const char *kKvNames[3] = {"k1v", "k2v", "k3v"};
constexpr const char *kKuStdNames[3] = {"k1u_std", "k2u_std", "k3u_std"};
constexpr const char *kKvStdNames[3] = {"k1v_std", "k2v_std", "k3v_std"};
constexpr const char *kIntrinsicsStdNames[4] = {"fx_std_px", "fy_std_px", "u0_std_px", "v0_std_px"};

// ---- SHA-256 ------------------------------------------------------------------------------------

// OpenSSL's: it uses the CPU's SHA instructions, about seven times our own portable version's
// speed, and an image set's digest reads every frame (a quarter of a gigabyte for 500 frames).
class Sha256
{
public:
    // Setting up a context only fails when memory is out, like any allocation here.
    Sha256() : m_ctx(EVP_MD_CTX_new())
    {
        if (!m_ctx || EVP_DigestInit_ex(m_ctx.get(), EVP_sha256(), nullptr) != 1)
            throw std::bad_alloc();
    }

    // Update and final cannot fail on a set-up SHA-256 context; a failure would be a broken
    // OpenSSL, and a wrong digest in a provenance is worse than stopping.
    void update(const void *data, std::size_t size)
    {
        if (size > 0 && EVP_DigestUpdate(m_ctx.get(), data, size) != 1)
            broken("EVP_DigestUpdate");
    }

    /// Finishes and returns the digest as lower-case hex. The object is spent afterwards.
    std::string hexDigest()
    {
        unsigned char digest[EVP_MAX_MD_SIZE];
        unsigned int length = 0;
        if (EVP_DigestFinal_ex(m_ctx.get(), digest, &length) != 1)
            broken("EVP_DigestFinal_ex");
        static const char kHex[] = "0123456789abcdef";
        std::string hex;
        hex.reserve(2 * length);
        for (unsigned int i = 0; i < length; ++i) {
            hex += kHex[digest[i] >> 4];
            hex += kHex[digest[i] & 0xf];
        }
        return hex;
    }

private:
    [[noreturn]] static void broken(const char *call)
    {
        std::fprintf(stderr, "hmanager: OpenSSL's %s failed on a SHA-256 digest\n", call);
        std::abort();
    }

    struct Free {
        void operator()(EVP_MD_CTX *c) const { EVP_MD_CTX_free(c); }
    };
    std::unique_ptr<EVP_MD_CTX, Free> m_ctx;
};

/// Streams a file into the digest, so that a large image set never sits in memory whole.
std::optional<Error> hashFileInto(Sha256 &sha, const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return makeError(path + ": cannot open for reading: " + std::strerror(errno));
    char buffer[1 << 16];
    while (in) {
        in.read(buffer, sizeof buffer);
        sha.update(buffer, static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad())
        return makeError(path + ": read error");
    return std::nullopt;
}

// ---- checks shared by the reader ----------------------------------------------------------------

bool isSha256Hex(const std::string &text)
{
    if (text.size() != 64)
        return false;
    for (char c : text)
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f')))
            return false;
    return true;
}

/// The day of the month exists (30 February does not): Gregorian leap years.
bool isRealDate(int year, int month, int day)
{
    static constexpr int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    return day <= kDays[month - 1] + (month == 2 && leap ? 1 : 0);
}

/// YYYY-MM-DDTHH:MM:SS[.fraction]Z, UTC only: a local time would make "which fit is newer"
/// depend on where the laptop was.
bool isUtcTimestamp(const std::string &text)
{
    auto digits = [&](std::size_t at, std::size_t count, int lo, int hi) {
        if (at + count > text.size())
            return false;
        int value = 0;
        for (std::size_t i = at; i < at + count; ++i) {
            if (text[i] < '0' || text[i] > '9')
                return false;
            value = value * 10 + (text[i] - '0');
        }
        return value >= lo && value <= hi;
    };
    auto is = [&](std::size_t at, char c) { return at < text.size() && text[at] == c; };
    if (!(digits(0, 4, 0, 9999) && is(4, '-') && digits(5, 2, 1, 12) && is(7, '-') &&
          digits(8, 2, 1, 31) && is(10, 'T') && digits(11, 2, 0, 23) && is(13, ':') &&
          digits(14, 2, 0, 59) && is(16, ':') && digits(17, 2, 0, 60)))
        return false;
    std::size_t at = 19;
    if (is(at, '.')) {
        ++at;
        const std::size_t first = at;
        while (at < text.size() && text[at] >= '0' && text[at] <= '9')
            ++at;
        if (at == first)
            return false;
    }
    return at + 1 == text.size() && text[at] == 'Z';
}

/// The date of a well-formed timestamp exists (isUtcTimestamp checks only 1..31).
bool dateExists(const std::string &timestamp)
{
    return isRealDate(std::stoi(timestamp.substr(0, 4)), std::stoi(timestamp.substr(5, 2)),
                      std::stoi(timestamp.substr(8, 2)));
}

/// A referenced file must stay inside the configuration's folder on the robot.
bool isSafeRelativePath(const std::string &path)
{
    if (path.empty() || path.front() == '/')
        return false;
    std::size_t start = 0;
    while (start <= path.size()) {
        const std::size_t slash = std::min(path.find('/', start), path.size());
        if (path.compare(start, slash - start, "..") == 0 && slash - start == 2)
            return false;
        start = slash + 1;
    }
    return true;
}

// ---- physical limits ----------------------------------------------------------------------------

// Image sizes the Nao's cameras deliver: 1280x960 at most (the V6 sensor's full frame); 160x120
// is the smallest mode, and a lens for a smaller "image" (width_px="1") describes no camera.
constexpr int kMinWidthPx = 160;
constexpr int kMaxWidthPx = 1280;
constexpr int kMinHeightPx = 120;
constexpr int kMaxHeightPx = 960;
// fx / width from 0.05 to 5: horizontal fields of view from about 11 to 169 degrees, far around
// the Nao's 57 degrees (fx = 0.88 * width); anything beyond is no lens (fx_px="1e-300").
constexpr double kMinFocalPerWidth = 0.05;
constexpr double kMaxFocalPerWidth = 5.0;
// Distortion coefficients in normalised coordinates: the Nao's are about 0.1; 100 would move a
// corner pixel by several image widths, so no lens has one beyond it.
constexpr double kMaxDistortion = 100.0;
// A mount's roll or tilt and the top/bottom offset's deviation beyond 0.5 rad (29 degrees) is a
// broken head, not a calibration: the offset is nominally 0.672 rad, so it may reach 1.2 rad.
constexpr double kMaxMountRad = 0.5;
constexpr double kMaxOffsetRad = 1.2;
// The same field bound as the image-set manifest's placements: 10 m either way, one turn.
constexpr double kMaxPlacementMm = 10000.0;
constexpr double kMaxHeadingRad = 2.0 * 3.14159265358979323846;

/// Six significant digits: a limit reads "0.05", not its double's last bits.
std::string limitText(double value)
{
    char buffer[32];
    const auto result =
        std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 6);
    return std::string(buffer, result.ptr);
}

std::optional<Error> requireWithin(const ElementReader &r, const char *name, double value,
                                   double min, double max, const std::string &why)
{
    if (value < min || value > max)
        return r.attributeError(name, std::string(name) + " " + formatDouble(value) +
                                          " is outside [" + limitText(min) + ", " +
                                          limitText(max) + "] (" + why + ")");
    return std::nullopt;
}

std::optional<Error> requirePositive(const ElementReader &r, const char *name, double value)
{
    if (!(value > 0.0))
        return r.attributeError(name, std::string(name) + " " + formatDouble(value) +
                                          " must be positive");
    return std::nullopt;
}

std::optional<Error> requireNonNegative(const ElementReader &r, const char *name, double value)
{
    if (value < 0.0)
        return r.attributeError(name, std::string(name) + " " + formatDouble(value) +
                                          " is negative");
    return std::nullopt;
}

std::optional<Error> requireNonNegative(const ElementReader &r, const char *name, int value)
{
    if (value < 0)
        return r.attributeError(name, std::string(name) + " " + std::to_string(value) +
                                          " is negative");
    return std::nullopt;
}

Error unknownElement(const std::string &source, const XMLElement *child,
                     const ElementReader &parent)
{
    return makeError(lineOf(source, child->GetLineNum()) + "unknown element <" + child->Name() +
                     "> in " + parent.describe());
}

// An element a later version added, in a file of an earlier one.
std::optional<Error> requireVersion(const std::string &source, const XMLElement *child,
                                    const ElementReader &parent, int file_version, int since)
{
    if (file_version >= since)
        return std::nullopt;
    return makeError(lineOf(source, child->GetLineNum()) + "<" + child->Name() + "> in " +
                     parent.describe() + " needs version " + std::to_string(since) +
                     " (the file says " + std::to_string(file_version) + ")");
}

Error repeatedElement(const std::string &source, const XMLElement *child,
                      const ElementReader &parent, int first_line)
{
    const ElementReader reader(source, child);
    return makeError(lineOf(source, child->GetLineNum()) + reader.describe() +
                     " appears more than once in " + parent.describe() + " (first on line " +
                     std::to_string(first_line) + ")");
}

/// Attributes consumed, no text, no child elements.
std::optional<Error> finishLeaf(const std::string &source, const ElementReader &r)
{
    HM_XML_TRY(r.finishAttributes());
    HM_XML_TRY(r.noText());
    if (const XMLElement *child = r.element()->FirstChildElement())
        return unknownElement(source, child, r);
    return std::nullopt;
}

// ---- reading ------------------------------------------------------------------------------------

std::optional<Error> readIntrinsics(const std::string &source, const XMLElement *e,
                                    LensCalibration &lens)
{
    ElementReader r(source, e);
    Intrinsics &in = lens.intrinsics;
    HM_XML_TRY(r.integer("width_px", in.width));
    HM_XML_TRY(r.integer("height_px", in.height));
    if (in.width < kMinWidthPx || in.width > kMaxWidthPx)
        return r.attributeError("width_px", "width_px " + std::to_string(in.width) +
                                                " is outside [" + std::to_string(kMinWidthPx) +
                                                ", " + std::to_string(kMaxWidthPx) +
                                                "] (the image widths a Nao camera delivers)");
    if (in.height < kMinHeightPx || in.height > kMaxHeightPx)
        return r.attributeError("height_px", "height_px " + std::to_string(in.height) +
                                                 " is outside [" + std::to_string(kMinHeightPx) +
                                                 ", " + std::to_string(kMaxHeightPx) +
                                                 "] (the image heights a Nao camera delivers)");
    const double w = in.width;
    const std::string fov = "0.05 to 5 times width_px: a field of view of 11 to 169 degrees";
    HM_XML_TRY(r.number("fx_px", in.fx));
    HM_XML_TRY(requireWithin(r, "fx_px", in.fx, kMinFocalPerWidth * w, kMaxFocalPerWidth * w, fov));
    HM_XML_TRY(r.number("fy_px", in.fy));
    HM_XML_TRY(requireWithin(r, "fy_px", in.fy, kMinFocalPerWidth * w, kMaxFocalPerWidth * w, fov));
    // The principal point lies near the image's centre; half an image beyond its edges is none.
    HM_XML_TRY(r.number("u0_px", in.u0));
    HM_XML_TRY(requireWithin(r, "u0_px", in.u0, -0.5 * w, 1.5 * w,
                             "within half an image of the image"));
    HM_XML_TRY(r.number("v0_px", in.v0));
    HM_XML_TRY(requireWithin(r, "v0_px", in.v0, -0.5 * in.height, 1.5 * in.height,
                             "within half an image of the image"));
    for (int i = 0; i < 4; ++i) {
        HM_XML_TRY(r.optionalNumber(kIntrinsicsStdNames[i], lens.intrinsics_std[i]));
        HM_XML_TRY(requireNonNegative(r, kIntrinsicsStdNames[i], lens.intrinsics_std[i]));
    }
    return finishLeaf(source, r);
}

std::optional<Error> readDistortion(const std::string &source, const XMLElement *e,
                                    LensCalibration &lens)
{
    ElementReader r(source, e);
    Distortion &d = lens.distortion;
    std::string model;
    HM_XML_TRY(r.text("model", model));
    const std::optional<DistortionModel> parsed = distortionModelFromString(model);
    if (!parsed)
        return r.attributeError("model", "unknown model '" + model +
                                             "' (expected none, per-axis-radial or brown)");
    d.model = *parsed;
    const std::string bend = "no lens bends that far";
    for (int i = 0; i < 3; ++i) {
        HM_XML_TRY(r.number(kKuNames[i], d.k_u[i]));
        HM_XML_TRY(requireWithin(r, kKuNames[i], d.k_u[i], -kMaxDistortion, kMaxDistortion, bend));
    }
    for (int i = 0; i < 3; ++i) {
        HM_XML_TRY(r.number(kKvNames[i], d.k_v[i]));
        HM_XML_TRY(requireWithin(r, kKvNames[i], d.k_v[i], -kMaxDistortion, kMaxDistortion, bend));
    }
    for (int i = 0; i < 3; ++i) {
        HM_XML_TRY(r.optionalNumber(kKuStdNames[i], lens.k_u_std[i]));
        HM_XML_TRY(requireNonNegative(r, kKuStdNames[i], lens.k_u_std[i]));
    }
    for (int i = 0; i < 3; ++i) {
        HM_XML_TRY(r.optionalNumber(kKvStdNames[i], lens.k_v_std[i]));
        HM_XML_TRY(requireNonNegative(r, kKvStdNames[i], lens.k_v_std[i]));
    }
    // The two contradictions a camera model would otherwise resolve silently, one way or other.
    for (int i = 0; i < 3; ++i) {
        if (d.model == DistortionModel::Brown && d.k_v[i] != d.k_u[i])
            return r.attributeError(kKvNames[i], std::string("model brown shares k1..k3 between "
                                                             "the axes, but ") +
                                                     kKvNames[i] + " differs from " + kKuNames[i]);
        if (d.model == DistortionModel::None && (d.k_u[i] != 0.0 || d.k_v[i] != 0.0))
            return r.attributeError(d.k_u[i] != 0.0 ? kKuNames[i] : kKvNames[i],
                                    std::string("model none has a non-zero coefficient ") +
                                        (d.k_u[i] != 0.0 ? kKuNames[i] : kKvNames[i]));
    }
    return finishLeaf(source, r);
}

std::optional<Error> readSweepFy(const std::string &source, const XMLElement *e, SweepFy &f)
{
    ElementReader r(source, e);
    HM_XML_TRY(r.number("fy_px", f.fy_px));
    HM_XML_TRY(requirePositive(r, "fy_px", f.fy_px));
    HM_XML_TRY(r.optionalNumber("fy_std_px", f.fy_std_px));
    HM_XML_TRY(requireNonNegative(r, "fy_std_px", f.fy_std_px));
    return finishLeaf(source, r);
}

std::optional<Error> readLens(const std::string &source, int version, const XMLElement *e,
                              LensCalibration &lens)
{
    ElementReader r(source, e);
    HM_XML_TRY(r.optionalNumber("rms_px", lens.rms_px));
    HM_XML_TRY(requireNonNegative(r, "rms_px", lens.rms_px));
    HM_XML_TRY(r.optionalInteger("views", lens.views));
    HM_XML_TRY(requireNonNegative(r, "views", lens.views));
    HM_XML_TRY(r.finishAttributes());
    HM_XML_TRY(r.noText());

    const XMLElement *intrinsics = nullptr;
    const XMLElement *distortion = nullptr;
    const XMLElement *sweep_fy = nullptr;
    for (const XMLElement *c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        const XMLElement **slot = nullptr;
        if (std::strcmp(c->Name(), "intrinsics") == 0) {
            slot = &intrinsics;
        } else if (std::strcmp(c->Name(), "distortion") == 0) {
            slot = &distortion;
        } else if (std::strcmp(c->Name(), "sweep-fy") == 0) {
            HM_XML_TRY(requireVersion(source, c, r, version, 4));
            slot = &sweep_fy;
        } else {
            return unknownElement(source, c, r);
        }
        if (*slot)
            return repeatedElement(source, c, r, (*slot)->GetLineNum());
        *slot = c;
    }
    if (!intrinsics)
        return r.error("has no <intrinsics> element");
    if (!distortion)
        return r.error("has no <distortion> element");
    HM_XML_TRY(readIntrinsics(source, intrinsics, lens));
    HM_XML_TRY(readDistortion(source, distortion, lens));
    if (sweep_fy) {
        SweepFy f;
        HM_XML_TRY(readSweepFy(source, sweep_fy, f));
        lens.sweep_fy = f;
    }
    return std::nullopt;
}

// <covariance values="..."/>: the coefficients' covariance, its upper triangle row by row. It
// must be one: the right count, a non-negative diagonal that agrees with the standard errors,
// and no correlation beyond 1.
std::optional<Error> readProfileCovariance(const std::string &source, const XMLElement *e,
                                           PitchProfile &p)
{
    ElementReader r(source, e);
    std::string text;
    HM_XML_TRY(r.text("values", text));
    HM_XML_TRY(finishLeaf(source, r));
    std::vector<double> v;
    std::istringstream in(text);
    std::string word;
    while (in >> word) {
        double x = 0.0;
        if (!xml::parseDouble(word.c_str(), x))
            return r.attributeError("values", "'" + word + "' (value " + std::to_string(v.size() + 1) +
                                                  ") is not a finite number");
        v.push_back(x);
    }
    const std::size_t n = p.coefficients.size();
    if (v.size() != n * (n + 1) / 2)
        return r.attributeError("values", "has " + std::to_string(v.size()) + " values; degree " +
                                              std::to_string(p.degree) + " needs " +
                                              std::to_string(n * (n + 1) / 2) +
                                              " (the upper triangle, row by row)");
    std::vector<double> diag(n, 0.0);
    for (std::size_t i = 0, k = 0; i < n; ++i) {
        diag[i] = v[k];
        k += n - i;
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (diag[i] < 0.0)
            return r.attributeError("values", "the variance of coefficient " + std::to_string(i) +
                                                  " is negative (" + formatDouble(diag[i]) + ")");
        if (!p.std_errors.empty() &&
            std::abs(std::sqrt(diag[i]) - p.std_errors[i]) > 1e-9 * std::max(1e-300, p.std_errors[i]) + 1e-300)
            return r.attributeError("values", "the variance of coefficient " + std::to_string(i) + " (" +
                                                  formatDouble(diag[i]) + ") disagrees with its std_error " +
                                                  formatDouble(p.std_errors[i]));
    }
    for (std::size_t i = 0, k = 0; i < n; ++i)
        for (std::size_t j = i; j < n; ++j, ++k)
            if (j > i && std::abs(v[k]) > (1.0 + 1e-9) * std::sqrt(diag[i] * diag[j]))
                return r.attributeError("values", "coefficients " + std::to_string(i) + " and " +
                                                      std::to_string(j) + " correlate beyond 1");
    p.covariance = std::move(v);
    return std::nullopt;
}

std::optional<Error> readPitchProfile(const std::string &source, int version, const XMLElement *e,
                                      PitchProfile &p)
{
    ElementReader r(source, e);
    std::string form;
    HM_XML_TRY(r.text("form", form));
    const std::optional<PitchProfile::Form> parsed = pitchProfileFormFromString(form);
    if (!parsed)
        return r.attributeError("form", "unknown form '" + form +
                                            "' (expected polynomial or angle-correction)");
    p.form = *parsed;
    HM_XML_TRY(r.integer("degree", p.degree));
    if (p.degree < 0)
        return r.attributeError("degree", "degree " + std::to_string(p.degree) + " is negative");
    if (p.degree > PitchProfile::kMaxDegree)
        return r.attributeError("degree", "degree " + std::to_string(p.degree) +
                                              " is above the maximum " +
                                              std::to_string(PitchProfile::kMaxDegree));
    HM_XML_TRY(r.number("centre_rad", p.centre_rad));
    HM_XML_TRY(r.number("scale_rad", p.scale_rad));
    // t = (alpha - centre) / scale: zero would divide by zero, negative only mirrors the
    // coefficients and is surely a mistake.
    HM_XML_TRY(requirePositive(r, "scale_rad", p.scale_rad));
    HM_XML_TRY(r.number("min_alpha_rad", p.min_alpha_rad));
    HM_XML_TRY(r.number("max_alpha_rad", p.max_alpha_rad));
    if (p.min_alpha_rad > p.max_alpha_rad)
        return r.attributeError("max_alpha_rad", "max_alpha_rad " +
                                                     formatDouble(p.max_alpha_rad) +
                                                     " is below min_alpha_rad " +
                                                     formatDouble(p.min_alpha_rad));
    HM_XML_TRY(r.optionalNumber("height_offset_mm", p.height_offset_mm));
    HM_XML_TRY(r.optionalNumber("rms_residual_mm", p.rms_residual_mm));
    HM_XML_TRY(requireNonNegative(r, "rms_residual_mm", p.rms_residual_mm));
    HM_XML_TRY(r.optionalInteger("points", p.points));
    HM_XML_TRY(requireNonNegative(r, "points", p.points));
    HM_XML_TRY(r.optionalInteger("outliers", p.outliers));
    HM_XML_TRY(requireNonNegative(r, "outliers", p.outliers));
    HM_XML_TRY(r.finishAttributes());
    HM_XML_TRY(r.noText());

    const std::size_t count = static_cast<std::size_t>(p.degree) + 1;
    // The count first: for a profile of the wrong length "needs 3" says more than the index
    // error the surplus coefficient would give.
    std::size_t listed = 0;
    for (const XMLElement *c = e->FirstChildElement("coefficient"); c;
         c = c->NextSiblingElement("coefficient"))
        ++listed;
    if (listed != count)
        return r.error("has " + std::to_string(listed) + " coefficients; degree " +
                       std::to_string(p.degree) + " needs " + std::to_string(count));
    std::vector<int> line_of_index(count, 0);
    p.coefficients.assign(count, 0.0);
    std::vector<double> std_errors(count, 0.0);
    std::size_t with_std = 0;
    const XMLElement *covariance = nullptr;
    for (const XMLElement *c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        if (std::strcmp(c->Name(), "covariance") == 0) {
            HM_XML_TRY(requireVersion(source, c, r, version, 3));
            if (covariance)
                return repeatedElement(source, c, r, covariance->GetLineNum());
            covariance = c;
            continue;
        }
        if (std::strcmp(c->Name(), "coefficient") != 0)
            return unknownElement(source, c, r);
        ElementReader cr(source, c);
        int index = 0;
        HM_XML_TRY(cr.integer("index", index));
        if (index < 0 || index > p.degree)
            return cr.attributeError("index", "index " + std::to_string(index) +
                                                  " is outside 0.." + std::to_string(p.degree) +
                                                  " (degree " + std::to_string(p.degree) + ")");
        const std::size_t i = static_cast<std::size_t>(index);
        if (line_of_index[i] != 0)
            return cr.attributeError("index", "index " + std::to_string(index) +
                                                  " appears more than once (first on line " +
                                                  std::to_string(line_of_index[i]) + ")");
        line_of_index[i] = c->GetLineNum();
        HM_XML_TRY(cr.number("value", p.coefficients[i]));
        if (cr.has("std_error")) {
            HM_XML_TRY(cr.number("std_error", std_errors[i]));
            HM_XML_TRY(requireNonNegative(cr, "std_error", std_errors[i]));
            ++with_std;
        }
        HM_XML_TRY(finishLeaf(source, cr));
    }
    // All or none: a partial set of standard errors would pair values with the wrong uncertainty.
    if (with_std != 0 && with_std != count)
        return r.error("has std_error on " + std::to_string(with_std) + " of " +
                       std::to_string(count) + " coefficients; give it on all or none");
    if (with_std == count)
        p.std_errors = std::move(std_errors);
    else
        p.std_errors.clear();
    p.covariance.clear();
    if (covariance)
        return readProfileCovariance(source, covariance, p);
    return std::nullopt;
}

// A child that may appear at most once, read into `out`: a second one is refused, naming the
// first one's line (kept in `first_line`).
template <typename T, typename Read>
std::optional<Error> readOnce(const std::string &source, const XMLElement *child, const ElementReader &parent,
                              int &first_line, std::optional<T> &out, Read read)
{
    if (first_line)
        return repeatedElement(source, child, parent, first_line);
    first_line = child->GetLineNum();
    T value;
    HM_XML_TRY(read(source, child, value));
    out = std::move(value);
    return std::nullopt;
}

std::optional<Error> readMount(const std::string &source, int version, const XMLElement *e, MountCorrection &m)
{
    ElementReader r(source, e);
    HM_XML_TRY(r.number("roll_rad", m.roll_rad));
    HM_XML_TRY(requireWithin(r, "roll_rad", m.roll_rad, -kMaxMountRad, kMaxMountRad,
                             "a camera mount's roll"));
    HM_XML_TRY(r.optionalNumber("roll_std_rad", m.roll_std_rad));
    HM_XML_TRY(requireNonNegative(r, "roll_std_rad", m.roll_std_rad));
    if (version >= 4) {
        HM_XML_TRY(r.optionalNumber("tilt_rad", m.tilt_rad));
        HM_XML_TRY(requireWithin(r, "tilt_rad", m.tilt_rad, -kMaxMountRad, kMaxMountRad,
                                 "a camera mount's tilt"));
        HM_XML_TRY(r.optionalNumber("tilt_std_rad", m.tilt_std_rad));
        HM_XML_TRY(requireNonNegative(r, "tilt_std_rad", m.tilt_std_rad));
    }
    return finishLeaf(source, r);
}

std::optional<Error> readCamera(const std::string &source, int version, ElementReader &r,
                                CameraCalibration &camera)
{
    HM_XML_TRY(r.finishAttributes());
    HM_XML_TRY(r.noText());
    int lens_line = 0;
    int profile_line = 0;
    int mount_line = 0;
    for (const XMLElement *c = r.element()->FirstChildElement(); c; c = c->NextSiblingElement()) {
        if (std::strcmp(c->Name(), "lens") == 0) {
            HM_XML_TRY(readOnce(source, c, r, lens_line, camera.lens,
                                [version](const std::string &s, const XMLElement *e, LensCalibration &l) {
                                    return readLens(s, version, e, l);
                                }));
        } else if (std::strcmp(c->Name(), "pitch-profile") == 0) {
            HM_XML_TRY(readOnce(source, c, r, profile_line, camera.pitch_profile,
                                [version](const std::string &s, const XMLElement *e, PitchProfile &p) {
                                    return readPitchProfile(s, version, e, p);
                                }));
        } else if (std::strcmp(c->Name(), "mount") == 0) {
            HM_XML_TRY(requireVersion(source, c, r, version, 2));
            HM_XML_TRY(readOnce(source, c, r, mount_line, camera.mount,
                                [version](const std::string &s, const XMLElement *e, MountCorrection &m) {
                                    return readMount(s, version, e, m);
                                }));
        } else {
            return unknownElement(source, c, r);
        }
    }
    return std::nullopt;
}

std::optional<Error> readOffset(const std::string &source, const XMLElement *e, CameraOffset &o)
{
    ElementReader r(source, e);
    HM_XML_TRY(r.number("pitch_rad", o.pitch_rad));
    HM_XML_TRY(requireWithin(r, "pitch_rad", o.pitch_rad, -kMaxOffsetRad, kMaxOffsetRad,
                             "a Nao's top/bottom camera offset"));
    HM_XML_TRY(r.number("yaw_rad", o.yaw_rad));
    HM_XML_TRY(requireWithin(r, "yaw_rad", o.yaw_rad, -kMaxMountRad, kMaxMountRad,
                             "a Nao's top/bottom camera offset"));
    HM_XML_TRY(r.optionalNumber("pitch_std_rad", o.pitch_std_rad));
    HM_XML_TRY(requireNonNegative(r, "pitch_std_rad", o.pitch_std_rad));
    HM_XML_TRY(r.optionalNumber("yaw_std_rad", o.yaw_std_rad));
    HM_XML_TRY(requireNonNegative(r, "yaw_std_rad", o.yaw_std_rad));
    HM_XML_TRY(r.optionalInteger("samples", o.samples));
    HM_XML_TRY(requireNonNegative(r, "samples", o.samples));
    return finishLeaf(source, r);
}

std::optional<Error> readPlacement(const std::string &source, const XMLElement *e, Placement &p)
{
    ElementReader r(source, e);
    HM_XML_TRY(r.number("x_mm", p.x_mm));
    HM_XML_TRY(requireWithin(r, "x_mm", p.x_mm, -kMaxPlacementMm, kMaxPlacementMm,
                             "off any field's carpet"));
    HM_XML_TRY(r.number("y_mm", p.y_mm));
    HM_XML_TRY(requireWithin(r, "y_mm", p.y_mm, -kMaxPlacementMm, kMaxPlacementMm,
                             "off any field's carpet"));
    HM_XML_TRY(r.number("heading_rad", p.heading_rad));
    HM_XML_TRY(requireWithin(r, "heading_rad", p.heading_rad, -kMaxHeadingRad, kMaxHeadingRad,
                             "more than one turn"));
    return finishLeaf(source, r);
}

std::optional<Error> readSha256(ElementReader &r, std::string &out)
{
    HM_XML_TRY(r.text("sha256", out));
    if (!isSha256Hex(out))
        return r.attributeError("sha256", "sha256 '" + out +
                                              "' is not 64 lower-case hexadecimal digits");
    return std::nullopt;
}

std::optional<Error> readFileReference(const std::string &source, const XMLElement *e,
                                       FileReference &f)
{
    ElementReader r(source, e);
    HM_XML_TRY(r.nonEmptyText("path", f.path));
    if (!isSafeRelativePath(f.path))
        return r.attributeError("path", "path '" + f.path +
                                            "' must be relative to the configuration's folder "
                                            "and must not contain '..'");
    HM_XML_TRY(readSha256(r, f.sha256));
    return finishLeaf(source, r);
}

std::optional<Error> readProvenance(const std::string &source, const XMLElement *e,
                                    Provenance &p)
{
    ElementReader r(source, e);
    HM_XML_TRY(r.nonEmptyText("fit", p.fit));
    HM_XML_TRY(r.nonEmptyText("tool_version", p.tool_version));
    HM_XML_TRY(r.text("date_utc", p.date_utc));
    if (!isUtcTimestamp(p.date_utc))
        return r.attributeError("date_utc", "date_utc '" + p.date_utc +
                                                "' is not a UTC time like 2026-12-14T10:00:00Z");
    if (!dateExists(p.date_utc))
        return r.attributeError("date_utc", "date_utc '" + p.date_utc +
                                                "' names a day its month does not have");
    HM_XML_TRY(r.finishAttributes());
    HM_XML_TRY(r.noText());

    std::map<std::string, int> figure_lines;
    for (const XMLElement *c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        ElementReader cr(source, c);
        if (std::strcmp(c->Name(), "imageset") == 0) {
            std::string digest;
            HM_XML_TRY(readSha256(cr, digest));
            HM_XML_TRY(finishLeaf(source, cr));
            p.imageset_digests.push_back(std::move(digest));
        } else if (std::strcmp(c->Name(), "figure") == 0) {
            std::string name;
            double value = 0.0;
            HM_XML_TRY(cr.nonEmptyText("name", name));
            HM_XML_TRY(cr.number("value", value));
            HM_XML_TRY(finishLeaf(source, cr));
            const auto [it, inserted] = figure_lines.emplace(name, c->GetLineNum());
            if (!inserted)
                return cr.error("appears more than once in " + r.describe() +
                                " (first on line " + std::to_string(it->second) + ")");
            p.figures[name] = value;
        } else {
            return unknownElement(source, c, r);
        }
    }
    return std::nullopt;
}

std::optional<Error> readDocument(const std::string &source, int version, ElementReader &root,
                                  RobotConfig &config)
{
    HM_XML_TRY(root.nonEmptyText("robot", config.robot_id));
    HM_XML_TRY(root.finishAttributes());
    HM_XML_TRY(root.noText());

    // Line of the first occurrence of each element that may appear once ("camera top", ...).
    std::map<std::string, int> first_line;
    auto once = [&](const std::string &key, const XMLElement *c) -> std::optional<Error> {
        const auto [it, inserted] = first_line.emplace(key, c->GetLineNum());
        if (!inserted)
            return repeatedElement(source, c, root, it->second);
        return std::nullopt;
    };

    for (const XMLElement *c = root.element()->FirstChildElement(); c;
         c = c->NextSiblingElement()) {
        const std::string name = c->Name();
        if (name == "camera") {
            ElementReader cr(source, c);
            std::string camera_name;
            HM_XML_TRY(cr.text("name", camera_name));
            const std::optional<CameraId> id = cameraIdFromString(camera_name);
            if (!id)
                return cr.attributeError("name", "unknown camera '" + camera_name +
                                                     "' (expected top or bottom)");
            HM_XML_TRY(once("camera " + camera_name, c));
            HM_XML_TRY(readCamera(source, version, cr, config.camera(*id)));
        } else if (name == "offset") {
            HM_XML_TRY(once(name, c));
            CameraOffset offset;
            HM_XML_TRY(readOffset(source, c, offset));
            config.offset = offset;
        } else if (name == "calibration-placement") {
            HM_XML_TRY(once(name, c));
            Placement placement;
            HM_XML_TRY(readPlacement(source, c, placement));
            config.calibration_placement = placement;
        } else if (name == "lut" || name == "landmark-profiles") {
            HM_XML_TRY(once(name, c));
            FileReference reference;
            HM_XML_TRY(readFileReference(source, c, reference));
            (name == "lut" ? config.lut : config.landmark_profiles) = std::move(reference);
        } else if (name == "provenance") {
            Provenance provenance;
            HM_XML_TRY(readProvenance(source, c, provenance));
            config.provenance.push_back(std::move(provenance));
        } else {
            return unknownElement(source, c, root);
        }
    }
    return std::nullopt;
}

// ---- writing ------------------------------------------------------------------------------------

void setNumber(XMLElement *e, const char *name, double value)
{
    e->SetAttribute(name, formatDouble(value).c_str());
}

void writeLens(XMLElement *camera, const LensCalibration &lens)
{
    XMLElement *e = camera->InsertNewChildElement("lens");
    setNumber(e, "rms_px", lens.rms_px);
    e->SetAttribute("views", lens.views);

    XMLElement *in = e->InsertNewChildElement("intrinsics");
    in->SetAttribute("width_px", lens.intrinsics.width);
    in->SetAttribute("height_px", lens.intrinsics.height);
    setNumber(in, "fx_px", lens.intrinsics.fx);
    setNumber(in, "fy_px", lens.intrinsics.fy);
    setNumber(in, "u0_px", lens.intrinsics.u0);
    setNumber(in, "v0_px", lens.intrinsics.v0);
    for (int i = 0; i < 4; ++i)
        setNumber(in, kIntrinsicsStdNames[i], lens.intrinsics_std[i]);

    XMLElement *d = e->InsertNewChildElement("distortion");
    d->SetAttribute("model", toString(lens.distortion.model).c_str());
    for (int i = 0; i < 3; ++i)
        setNumber(d, kKuNames[i], lens.distortion.k_u[i]);
    for (int i = 0; i < 3; ++i)
        setNumber(d, kKvNames[i], lens.distortion.k_v[i]);
    for (int i = 0; i < 3; ++i)
        setNumber(d, kKuStdNames[i], lens.k_u_std[i]);
    for (int i = 0; i < 3; ++i)
        setNumber(d, kKvStdNames[i], lens.k_v_std[i]);
    if (lens.sweep_fy) {
        XMLElement *f = e->InsertNewChildElement("sweep-fy");
        setNumber(f, "fy_px", lens.sweep_fy->fy_px);
        setNumber(f, "fy_std_px", lens.sweep_fy->fy_std_px);
    }
}

void writePitchProfile(XMLElement *camera, const PitchProfile &p)
{
    XMLElement *e = camera->InsertNewChildElement("pitch-profile");
    e->SetAttribute("form", toString(p.form).c_str());
    e->SetAttribute("degree", p.degree);
    setNumber(e, "centre_rad", p.centre_rad);
    setNumber(e, "scale_rad", p.scale_rad);
    setNumber(e, "min_alpha_rad", p.min_alpha_rad);
    setNumber(e, "max_alpha_rad", p.max_alpha_rad);
    setNumber(e, "height_offset_mm", p.height_offset_mm);
    setNumber(e, "rms_residual_mm", p.rms_residual_mm);
    e->SetAttribute("points", p.points);
    e->SetAttribute("outliers", p.outliers);
    // Written as held, even when inconsistent with degree: validate() then reports the mismatch
    // with the reader's words instead of this function hiding it.
    for (std::size_t i = 0; i < p.coefficients.size(); ++i) {
        XMLElement *c = e->InsertNewChildElement("coefficient");
        c->SetAttribute("index", static_cast<int>(i));
        setNumber(c, "value", p.coefficients[i]);
        if (i < p.std_errors.size())
            setNumber(c, "std_error", p.std_errors[i]);
    }
    if (!p.covariance.empty()) {
        std::string values;
        for (double v : p.covariance)
            values += (values.empty() ? "" : " ") + formatDouble(v);
        e->InsertNewChildElement("covariance")->SetAttribute("values", values.c_str());
    }
}

void writeFileReference(XMLElement *root, const char *name, const FileReference &f)
{
    XMLElement *e = root->InsertNewChildElement(name);
    e->SetAttribute("path", f.path.c_str());
    e->SetAttribute("sha256", f.sha256.c_str());
}

} // namespace

Intrinsics LensCalibration::inUse() const
{
    Intrinsics in = intrinsics;
    if (sweep_fy)
        in.fy = sweep_fy->fy_px;
    return in;
}

// ---- names --------------------------------------------------------------------------------------

std::string toString(PitchProfile::Form form)
{
    return form == PitchProfile::Form::Polynomial ? "polynomial" : "angle-correction";
}

std::optional<PitchProfile::Form> pitchProfileFormFromString(const std::string &name)
{
    if (name == "polynomial")
        return PitchProfile::Form::Polynomial;
    if (name == "angle-correction")
        return PitchProfile::Form::AngleCorrection;
    return std::nullopt;
}

// ---- RobotConfig --------------------------------------------------------------------------------

Result<RobotConfig> RobotConfig::read(const std::string &path)
{
    // Only a regular file of bounded size: a FIFO would block, a device never end. A full
    // configuration is about 5 kB.
    std::error_code ec;
    if (fs::exists(path, ec) && !fs::is_regular_file(path, ec))
        return makeError(path + ": not a regular file");
    if (const std::uintmax_t bytes = fs::file_size(path, ec); !ec && bytes > kMaxConfigBytes)
        return makeError(path + ": " + std::to_string(bytes) + " bytes, more than the " +
                         std::to_string(kMaxConfigBytes) + " a configuration may have");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return makeError(path + ": cannot open: " + std::strerror(errno));
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad())
        return makeError(path + ": read error");
    return parse(bytes, path);
}

Result<RobotConfig> RobotConfig::parse(const std::string &xml, const std::string &source_name)
{
    tinyxml2::XMLDocument doc;
    if (std::optional<Error> error = xml::parseXml(source_name, xml, doc))
        return std::move(*error);
    const XMLElement *root = doc.RootElement();
    if (!root)
        return makeError(source_name + ": no root element");
    if (std::strcmp(root->Name(), kRootName) != 0)
        return makeError(lineOf(source_name, root->GetLineNum()) + "root element is <" +
                         root->Name() + ">, expected <" + kRootName + ">");
    if (const XMLElement *second = root->NextSiblingElement())
        return makeError(lineOf(source_name, second->GetLineNum()) + "second root element <" +
                         second->Name() + ">");

    // The version comes first and alone: a newer file is refused before any of it is read, so
    // that no caller ever sees a configuration with the parts this version understood.
    ElementReader reader(source_name, root);
    const char *version_text = reader.raw("version");
    if (!version_text)
        return reader.error("is missing attribute 'version'");
    int version = 0;
    if (!xml::parseInt(version_text, version) || version < 1)
        return reader.attributeError("version", std::string("version '") + version_text +
                                                    "' is not a positive integer");
    if (version > kVersion)
        return makeError(source_name + ": version " + std::to_string(version) +
                         " is newer than this hmanager supports (" + std::to_string(kVersion) +
                         ")");

    RobotConfig config;
    if (std::optional<Error> error = readDocument(source_name, version, reader, config))
        return std::move(*error);
    return config;
}

std::string RobotConfig::toXml() const
{
    tinyxml2::XMLDocument doc;
    doc.InsertEndChild(doc.NewDeclaration());
    doc.InsertEndChild(doc.NewComment(" hmanager robot configuration; format: docs/config.md "));
    XMLElement *root = doc.NewElement(kRootName);
    doc.InsertEndChild(root);
    root->SetAttribute("version", kVersion);
    root->SetAttribute("robot", robot_id.c_str());

    // Fixed order (the schema's): the same configuration always gives the same bytes, so a
    // digest or a diff of two files means something.
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        const CameraCalibration &calibration = camera(id);
        if (!calibration.lens && !calibration.pitch_profile && !calibration.mount)
            continue;
        XMLElement *e = root->InsertNewChildElement("camera");
        e->SetAttribute("name", hm::toString(id).c_str());
        if (calibration.lens)
            writeLens(e, *calibration.lens);
        if (calibration.pitch_profile)
            writePitchProfile(e, *calibration.pitch_profile);
        if (calibration.mount) {
            XMLElement *m = e->InsertNewChildElement("mount");
            setNumber(m, "roll_rad", calibration.mount->roll_rad);
            setNumber(m, "roll_std_rad", calibration.mount->roll_std_rad);
            setNumber(m, "tilt_rad", calibration.mount->tilt_rad);
            setNumber(m, "tilt_std_rad", calibration.mount->tilt_std_rad);
        }
    }
    if (offset) {
        XMLElement *e = root->InsertNewChildElement("offset");
        setNumber(e, "pitch_rad", offset->pitch_rad);
        setNumber(e, "yaw_rad", offset->yaw_rad);
        setNumber(e, "pitch_std_rad", offset->pitch_std_rad);
        setNumber(e, "yaw_std_rad", offset->yaw_std_rad);
        e->SetAttribute("samples", offset->samples);
    }
    if (calibration_placement) {
        XMLElement *e = root->InsertNewChildElement("calibration-placement");
        setNumber(e, "x_mm", calibration_placement->x_mm);
        setNumber(e, "y_mm", calibration_placement->y_mm);
        setNumber(e, "heading_rad", calibration_placement->heading_rad);
    }
    if (lut)
        writeFileReference(root, "lut", *lut);
    if (landmark_profiles)
        writeFileReference(root, "landmark-profiles", *landmark_profiles);
    for (const Provenance &p : provenance) {
        XMLElement *e = root->InsertNewChildElement("provenance");
        e->SetAttribute("fit", p.fit.c_str());
        e->SetAttribute("tool_version", p.tool_version.c_str());
        e->SetAttribute("date_utc", p.date_utc.c_str());
        for (const std::string &digest : p.imageset_digests)
            e->InsertNewChildElement("imageset")->SetAttribute("sha256", digest.c_str());
        for (const auto &[name, value] : p.figures) { // std::map: sorted by name
            XMLElement *f = e->InsertNewChildElement("figure");
            f->SetAttribute("name", name.c_str());
            setNumber(f, "value", value);
        }
    }

    tinyxml2::XMLPrinter printer;
    doc.Print(&printer);
    return std::string(printer.CStr());
}

Status RobotConfig::validate() const
{
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        const std::optional<PitchProfile> &p = camera(id).pitch_profile;
        // The one inconsistency toXml() cannot show: it writes std_error only beside a value.
        if (p && p->std_errors.size() > p->coefficients.size())
            return makeError("camera " + hm::toString(id) + ": pitch profile has " +
                             std::to_string(p->std_errors.size()) + " std errors for " +
                             std::to_string(p->coefficients.size()) + " coefficients");
    }
    // Everything else is checked by reading back what would be written: the writer can then
    // never produce a file the reader refuses, and the checks live in one place.
    const Result<RobotConfig> back = parse(toXml(), kGeneratedSource);
    if (!back)
        return back.error();
    return Status::success();
}

Status RobotConfig::write(const std::string &path) const
{
    if (path.empty())
        return makeError("no path given for the robot configuration");
    const Status valid = validate();
    if (!valid)
        return makeError(path + ": refusing to write an invalid configuration: " +
                         valid.message());
    return writeFileAtomically(path, toXml());
}

// ---- digests ------------------------------------------------------------------------------------

std::string sha256Hex(const std::string &bytes)
{
    Sha256 sha;
    sha.update(bytes.data(), bytes.size());
    return sha.hexDigest();
}

Result<std::string> sha256File(const std::string &path)
{
    std::error_code ec;
    if (fs::is_directory(path, ec))
        return makeError(path + ": is a folder, not a file");
    Sha256 sha;
    if (std::optional<Error> error = hashFileInto(sha, path))
        return std::move(*error);
    return sha.hexDigest();
}

Result<std::string> imageSetDigest(const std::string &dir)
{
    // read() checks that every frame exists and stays inside the folder before we hash anything.
    Result<ImageSet> set = ImageSet::read(dir);
    if (!set)
        return set.error();
    Sha256 sha;
    if (std::optional<Error> error = hashFileInto(sha, (fs::path(dir) / kManifestName).string()))
        return std::move(*error);
    for (const FrameInfo &frame : set->frames)
        if (std::optional<Error> error = hashFileInto(sha, (fs::path(dir) / frame.file).string()))
            return std::move(*error);
    return sha.hexDigest();
}

Result<std::string> ImageSetDigests::of(const std::string &dir)
{
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (auto it = m_digests.find(dir); it != m_digests.end())
            return it->second;
    }
    Result<std::string> digest = imageSetDigest(dir);
    if (digest) {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_digests.emplace(dir, *digest);
    }
    return digest;
}

} // namespace hm
