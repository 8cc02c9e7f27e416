#include "hm/core/imageset.h"

#include "hm/core/head_aiming.h"
#include "hm/core/yuyv.h"

#include "xml_util.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tinyxml2.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <unistd.h>
#endif

namespace fs = std::filesystem;

namespace hm {

namespace {

constexpr const char *kManifestName = "manifest.xml";
constexpr const char *kTruthName = "truth.xml";
constexpr const char *kFramesDir = "frames";
constexpr std::uintmax_t kMaxManifestBytes = 64u << 20;

// ---- names --------------------------------------------------------------------------------------

struct PurposeName {
    Purpose purpose;
    const char *name;
};
constexpr PurposeName kPurposeNames[] = {
    {Purpose::PitchSweep, "pitch-sweep"}, {Purpose::Offset, "offset"},
    {Purpose::RadialSweep, "radial-sweep"}, {Purpose::Colour, "colour"},
    {Purpose::Validation, "validation"},  {Purpose::Free, "free"},
};

struct FormatName {
    ImageFormat format;
    const char *name;
    const char *extension;
};
constexpr FormatName kFormatNames[] = {
    {ImageFormat::Png, "png", ".png"},
    {ImageFormat::Jpeg, "jpeg", ".jpg"},
    {ImageFormat::Yuyv, "yuyv", ".yuyv"},
};

const char *extensionOf(ImageFormat format)
{
    for (const FormatName &entry : kFormatNames)
        if (entry.format == format)
            return entry.extension;
    return ".bin";
}

const char *toString(PlacementKind kind)
{
    return kind == PlacementKind::Measured ? "measured" : "nominal";
}

std::optional<PlacementKind> placementKindFromString(const std::string &name)
{
    if (name == "nominal")
        return PlacementKind::Nominal;
    if (name == "measured")
        return PlacementKind::Measured;
    return std::nullopt;
}

std::string sizeString(int width, int height)
{
    return std::to_string(width) + "x" + std::to_string(height);
}

// ---- numbers ------------------------------------------------------------------------------------

// std::to_chars / std::from_chars: the shortest text that reads back to the same double, and
// independent of the C locale (a Qt application sets LC_NUMERIC from the environment, and a German
// locale would otherwise write "0,5").
std::string formatDouble(double value)
{
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
}

bool parseDouble(const char *text, double &value)
{
    const char *end = text + std::char_traits<char>::length(text);
    const auto result = std::from_chars(text, end, value);
    return result.ec == std::errc() && result.ptr == end && std::isfinite(value);
}

bool parseInt(const char *text, int &value)
{
    const char *end = text + std::char_traits<char>::length(text);
    const auto result = std::from_chars(text, end, value);
    return result.ec == std::errc() && result.ptr == end;
}

// ---- physical limits ----------------------------------------------------------------------------

// Head readings may exceed the joint ranges (HeadLimits) a little: sensor noise and a servo pushed
// past its stop. 0.1 rad (5.7 degrees) is far beyond both and refuses every reading no Nao makes.
constexpr double kHeadMarginRad = 0.1;
// The camera's optical centre above the ground: a Nao is 574 mm tall; its top camera is about
// 510 mm up standing, its bottom camera about 460 mm, and a deep crouch or sitting brings them
// to about 350 mm. 300..700 mm holds every posture with room to spare (0: not recorded).
constexpr double kMinCameraHeightMm = 300.0;
constexpr double kMaxCameraHeightMm = 700.0;
// The reader does not know the field's size: 10 m either way holds every SPL carpet (the 2020
// field is 10.4 x 7.4 m) with its surround.
constexpr double kMaxPlacementMm = 10000.0;
// A heading beyond one turn either way is no orientation a recorder writes.
constexpr double kMaxHeadingRad = 2.0 * 3.14159265358979323846;

/// Six significant digits: a limit reads "-2.1857", not its double's last bits.
std::string limitText(double value)
{
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value,
                                      std::chars_format::general, 6);
    return std::string(buffer, result.ptr);
}

std::string rangeText(double min, double max)
{
    return "[" + limitText(min) + ", " + limitText(max) + "]";
}

// ---- manifest parsing ---------------------------------------------------------------------------

/// Reads attributes of one element and reports errors as "manifest.xml:LINE: <element> ...".
class AttributeReader
{
public:
    AttributeReader(const std::string &manifest_path, const tinyxml2::XMLElement *element)
        : m_manifest_path(manifest_path), m_element(element)
    {}

    std::string where() const
    {
        return m_manifest_path + ":" + std::to_string(m_element->GetLineNum()) + ": <" +
               m_element->Name() + ">";
    }

    Error error(const std::string &what) const { return makeError(where() + " " + what); }

    const char *text(const char *name) const { return m_element->Attribute(name); }

    std::optional<Error> requireText(const char *name, std::string &out) const
    {
        const char *value = text(name);
        if (!value)
            return error(std::string("is missing attribute ") + name);
        out = value;
        return std::nullopt;
    }

    std::optional<Error> requireDouble(const char *name, double &out) const
    {
        const char *value = text(name);
        if (!value)
            return error(std::string("is missing attribute ") + name);
        if (!parseDouble(value, out))
            return error(std::string("attribute ") + name + "=\"" + value +
                         "\" is not a finite number");
        return std::nullopt;
    }

    /// A finite number within [min, max]; `why` names the limit in the message.
    std::optional<Error> requireDoubleIn(const char *name, double &out, double min, double max,
                                         const char *why) const
    {
        if (std::optional<Error> bad = requireDouble(name, out))
            return bad;
        if (out < min || out > max)
            return error(std::string("attribute ") + name + "=\"" + text(name) +
                         "\" is outside " + rangeText(min, max) + " (" + why + ")");
        return std::nullopt;
    }

    std::optional<Error> requirePositiveInt(const char *name, int &out) const
    {
        const char *value = text(name);
        if (!value)
            return error(std::string("is missing attribute ") + name);
        if (!parseInt(value, out))
            return error(std::string("attribute ") + name + "=\"" + value +
                         "\" is not an integer");
        if (out <= 0)
            return error(std::string("attribute ") + name + "=\"" + value +
                         "\" must be positive");
        return std::nullopt;
    }

private:
    const std::string &m_manifest_path;
    const tinyxml2::XMLElement *m_element;
};

#define HM_TRY(expr)                                                                               \
    do {                                                                                           \
        if (std::optional<Error> hm_try_error = (expr))                                            \
            return std::move(*hm_try_error);                                                       \
    } while (false)

Result<FramePlacement> readPlacement(const AttributeReader &reader)
{
    FramePlacement placement;
    HM_TRY(reader.requireDoubleIn("x_mm", placement.placement.x_mm, -kMaxPlacementMm,
                                  kMaxPlacementMm, "off any field's carpet"));
    HM_TRY(reader.requireDoubleIn("y_mm", placement.placement.y_mm, -kMaxPlacementMm,
                                  kMaxPlacementMm, "off any field's carpet"));
    HM_TRY(reader.requireDoubleIn("heading_rad", placement.placement.heading_rad,
                                  -kMaxHeadingRad, kMaxHeadingRad, "more than one turn"));
    std::string kind;
    HM_TRY(reader.requireText("kind", kind));
    const std::optional<PlacementKind> parsed = placementKindFromString(kind);
    if (!parsed)
        return reader.error("unknown kind \"" + kind + "\" (expected nominal or measured)");
    placement.kind = *parsed;
    return placement;
}

Result<FrameInfo> readFrame(const std::string &manifest_path, const tinyxml2::XMLElement *element,
                            const std::string &set_robot_id)
{
    const AttributeReader reader(manifest_path, element);
    FrameInfo frame;

    HM_TRY(reader.requireText("file", frame.file));
    if (frame.file.empty())
        return reader.error("has an empty file attribute");
    // A tab or newline is valid XML but no file name a recorder writes; it would split messages.
    for (const char c : frame.file)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
            return reader.error("file name holds control character " + std::to_string(int(c)) +
                                " (not allowed in frame file names)");

    std::string name;
    HM_TRY(reader.requireText("camera", name));
    const std::optional<CameraId> camera = cameraIdFromString(name);
    if (!camera)
        return reader.error("unknown camera \"" + name + "\" (expected top or bottom)");
    frame.camera = *camera;

    HM_TRY(reader.requireText("purpose", name));
    const std::optional<Purpose> purpose = purposeFromString(name);
    if (!purpose)
        return reader.error("unknown purpose \"" + name + "\"");
    frame.purpose = *purpose;

    HM_TRY(reader.requireText("format", name));
    const std::optional<ImageFormat> format = imageFormatFromString(name);
    if (!format)
        return reader.error("unknown format \"" + name + "\" (expected png, jpeg or yuyv)");
    frame.format = *format;

    HM_TRY(reader.requirePositiveInt("width", frame.width));
    HM_TRY(reader.requirePositiveInt("height", frame.height));
    if (frame.format == ImageFormat::Yuyv && frame.width % 2 != 0)
        return reader.error("width " + std::to_string(frame.width) +
                            " is odd; YUYV needs an even width");

    const HeadLimits head;
    HM_TRY(reader.requireDoubleIn("head_yaw_rad", frame.head.yaw_rad,
                                  head.min_yaw_rad - kHeadMarginRad,
                                  head.max_yaw_rad + kHeadMarginRad,
                                  "the Nao's head yaw range with a margin of 0.1 rad"));
    HM_TRY(reader.requireDoubleIn("head_pitch_rad", frame.head.pitch_rad,
                                  head.min_pitch_rad - kHeadMarginRad,
                                  head.max_pitch_rad + kHeadMarginRad,
                                  "the Nao's head pitch range with a margin of 0.1 rad"));
    HM_TRY(reader.requireDouble("camera_height_mm", frame.camera_height_mm));
    if (frame.camera_height_mm != 0.0 && (frame.camera_height_mm < kMinCameraHeightMm ||
                                          frame.camera_height_mm > kMaxCameraHeightMm))
        return reader.error(std::string("attribute camera_height_mm=\"") +
                            reader.text("camera_height_mm") +
                            "\" is outside " + rangeText(kMinCameraHeightMm, kMaxCameraHeightMm) +
                            " (a Nao's camera heights; 0 means not recorded)");
    HM_TRY(reader.requireDouble("timestamp_s", frame.timestamp_s));

    const char *robot = reader.text("robot");
    frame.robot_id = robot ? robot : set_robot_id;

    const tinyxml2::XMLElement *placement = element->FirstChildElement("placement");
    if (placement) {
        if (placement->NextSiblingElement("placement"))
            return AttributeReader(manifest_path, placement->NextSiblingElement("placement"))
                .error("appears twice in one frame");
        Result<FramePlacement> parsed = readPlacement(AttributeReader(manifest_path, placement));
        if (!parsed)
            return parsed.error();
        frame.placement = std::move(parsed).value();
    }
    return frame;
}

#undef HM_TRY

// ---- paths --------------------------------------------------------------------------------------

/// Resolves a frame's path inside the set's folder. Refuses absolute paths, "..", and anything
/// (a symlink of the frame or of a folder on the way) that resolves outside the folder: a
/// manifest from elsewhere must not make us read, or a writer overwrite, arbitrary files.
Result<fs::path> resolveInside(const std::string &dir, const std::string &file)
{
    const fs::path relative(file);
    if (relative.empty())
        return makeError("empty frame path");
    if (relative.is_absolute() || relative.has_root_name() || relative.has_root_directory())
        return makeError("frame path " + file +
                         " is absolute; frame paths must be relative to the set's folder");
    for (const fs::path &part : relative)
        if (part == "..")
            return makeError("frame path " + file + " contains \"..\" and would leave the folder");

    std::error_code ec;
    const fs::path base = fs::weakly_canonical(fs::absolute(fs::path(dir), ec), ec);
    if (ec)
        return makeError(dir + ": cannot resolve folder: " + ec.message());
    const fs::path full = fs::weakly_canonical(base / relative, ec);
    if (ec)
        return makeError("frame path " + file + ": cannot resolve: " + ec.message());

    // Component-wise prefix test, so that /sets/a is not taken to contain /sets/ab/x.png.
    auto base_end = base.end();
    if (!base.empty() && std::prev(base_end)->empty())
        --base_end; // a trailing separator is an empty last component
    const auto mismatch = std::mismatch(base.begin(), base_end, full.begin(), full.end());
    if (mismatch.first != base_end || mismatch.second == full.end())
        return makeError("frame path " + file + " resolves to " + full.string() +
                         ", outside the set's folder");
    return full;
}

// ---- file io ------------------------------------------------------------------------------------

/// The format the bytes' signature names: PNG's eight bytes or JPEG's SOI marker; Yuyv (raw,
/// no signature) for anything else.
ImageFormat signatureFormat(const std::vector<unsigned char> &b)
{
    static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (b.size() >= 8 && std::equal(kPng, kPng + 8, b.begin()))
        return ImageFormat::Png;
    if (b.size() >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff)
        return ImageFormat::Jpeg;
    return ImageFormat::Yuyv;
}

/// Width and height as the header declares them: PNG's IHDR, or a JPEG's first start-of-frame
/// marker. Nothing when the header cannot be read (the decoder then says what is wrong).
std::optional<std::pair<int, int>> headerSize(const std::vector<unsigned char> &b,
                                              ImageFormat format)
{
    auto be16 = [&](std::size_t at) { return int(b[at]) << 8 | int(b[at + 1]); };
    if (format == ImageFormat::Png) {
        if (b.size() < 24 || std::memcmp(&b[12], "IHDR", 4) != 0)
            return std::nullopt;
        const std::uint32_t w = std::uint32_t(be16(16)) << 16 | std::uint32_t(be16(18));
        const std::uint32_t h = std::uint32_t(be16(20)) << 16 | std::uint32_t(be16(22));
        if (w > 0x7fffffffu || h > 0x7fffffffu)
            return std::pair<int, int>{-1, -1};
        return std::pair<int, int>{int(w), int(h)};
    }
    if (format == ImageFormat::Jpeg) {
        // Markers after SOI: FF xx, then a 16-bit length covering the segment; SOFn (C0..CF but
        // C4 DHT, C8 JPG, CC DAC) holds precision, height, width.
        std::size_t at = 2;
        while (at + 4 <= b.size()) {
            if (b[at] != 0xff)
                return std::nullopt;
            const unsigned char marker = b[at + 1];
            if (marker == 0xff) { // fill byte
                ++at;
                continue;
            }
            if (marker == 0xd8 || (marker >= 0xd0 && marker <= 0xd7) || marker == 0x01) {
                at += 2;
                continue;
            }
            if (marker == 0xd9 || marker == 0xda) // end of image, start of scan: no frame header
                return std::nullopt;
            const std::size_t length = std::size_t(be16(at + 2));
            if (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 &&
                marker != 0xcc) {
                if (length < 7 || at + 9 > b.size())
                    return std::nullopt;
                return std::pair<int, int>{be16(at + 7), be16(at + 5)};
            }
            if (length < 2)
                return std::nullopt;
            at += 2 + length;
        }
    }
    return std::nullopt;
}

Result<std::vector<unsigned char>> readBytes(const fs::path &path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return makeError(path.string() + ": cannot open for reading");
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    if (in.bad())
        return makeError(path.string() + ": read error");
    return bytes;
}

Status writeBytes(const fs::path &path, const unsigned char *data, std::size_t size)
{
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out)
        return makeError(path.string() + ": cannot open for writing");
    out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
    out.flush();
    if (!out)
        return makeError(path.string() + ": write failed (disk full?)");
    return Status::success();
}

/// fsync so that the rename that follows never publishes a manifest whose bytes are still only in
/// the page cache (after a power cut the new name could otherwise point at an empty file).
bool syncFile(std::FILE *file)
{
#if defined(__unix__) || defined(__APPLE__)
    return ::fsync(::fileno(file)) == 0;
#else
    (void)file;
    return true;
#endif
}

void syncDirectory(const fs::path &dir)
{
#if defined(__unix__) || defined(__APPLE__)
    const int fd = ::open(dir.c_str(), O_RDONLY);
    if (fd >= 0) {
        ::fsync(fd); // best effort: the rename itself already happened
        ::close(fd);
    }
#else
    (void)dir;
#endif
}

// ---- validation shared by the writer and writeManifest ------------------------------------------

std::optional<Error> validateFrame(const FrameInfo &frame, std::size_t index)
{
    const std::string where = "frame " + std::to_string(index) + " (" + frame.file + "): ";
    if (frame.width <= 0 || frame.height <= 0)
        return makeError(where + "size " + sizeString(frame.width, frame.height) +
                         " is not positive");
    const double values[] = {frame.head.yaw_rad, frame.head.pitch_rad, frame.camera_height_mm,
                             frame.timestamp_s};
    for (double value : values)
        if (!std::isfinite(value))
            return makeError(where + "head angles, camera height and timestamp must be finite");
    if (frame.placement) {
        const Placement &p = frame.placement->placement;
        if (!std::isfinite(p.x_mm) || !std::isfinite(p.y_mm) || !std::isfinite(p.heading_rad))
            return makeError(where + "placement must be finite");
    }
    return std::nullopt;
}

} // namespace

// ---- names (public) -----------------------------------------------------------------------------

std::string toString(Purpose purpose)
{
    for (const PurposeName &entry : kPurposeNames)
        if (entry.purpose == purpose)
            return entry.name;
    return "free";
}

std::optional<Purpose> purposeFromString(const std::string &name)
{
    for (const PurposeName &entry : kPurposeNames)
        if (name == entry.name)
            return entry.purpose;
    return std::nullopt;
}

std::string toString(ImageFormat format)
{
    for (const FormatName &entry : kFormatNames)
        if (entry.format == format)
            return entry.name;
    return "png";
}

std::optional<ImageFormat> imageFormatFromString(const std::string &name)
{
    for (const FormatName &entry : kFormatNames)
        if (name == entry.name)
            return entry.format;
    return std::nullopt;
}

// ---- ImageSet -----------------------------------------------------------------------------------

Result<ImageSet> ImageSet::read(const std::string &dir)
{
    const std::string manifest_path = (fs::path(dir) / kManifestName).string();
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        return makeError(dir + ": no such folder");
    if (!fs::is_regular_file(manifest_path, ec))
        return makeError(manifest_path + ": missing (not an image set?)");

    // Bounded before it is read: a manifest of 100,000 frames is about 30 MB.
    const std::uintmax_t bytes = fs::file_size(manifest_path, ec);
    if (!ec && bytes > kMaxManifestBytes)
        return makeError(manifest_path + ": " + std::to_string(bytes) + " bytes, more than the " +
                         std::to_string(kMaxManifestBytes) + " a manifest may have");
    Result<std::vector<unsigned char>> raw = readBytes(manifest_path);
    if (!raw)
        return raw.error();
    const std::string text(raw->begin(), raw->end());
    tinyxml2::XMLDocument doc;
    if (std::optional<Error> error = xml::parseXml(manifest_path, text, doc))
        return std::move(*error);

    const tinyxml2::XMLElement *root = doc.RootElement();
    if (!root)
        return makeError(manifest_path + ": no root element");
    if (std::string(root->Name()) != "imageset")
        return makeError(manifest_path + ":" + std::to_string(root->GetLineNum()) +
                         ": root element is <" + root->Name() + ">, expected <imageset>");
    if (std::optional<Error> error = xml::secondRootError(manifest_path, root))
        return std::move(*error);

    const AttributeReader root_reader(manifest_path, root);
    const char *version_text = root->Attribute("version");
    int version = 0;
    if (!version_text)
        return root_reader.error("is missing attribute version");
    if (!parseInt(version_text, version) || version < 1)
        return root_reader.error(std::string("version \"") + version_text +
                                 "\" is not a positive integer");
    if (version > kVersion)
        return makeError(manifest_path + ": version " + std::to_string(version) +
                         " is newer than this hmanager supports (" + std::to_string(kVersion) +
                         ")");

    ImageSet set;
    set.dir = dir;
    if (const char *field = root->Attribute("field"))
        set.field_preset = field;
    if (const char *robot = root->Attribute("robot"))
        set.robot_id = robot;

    std::map<std::string, int> seen_files; // normalised path -> line of first use
    for (const tinyxml2::XMLElement *element = root->FirstChildElement("frame"); element;
         element = element->NextSiblingElement("frame")) {
        Result<FrameInfo> frame = readFrame(manifest_path, element, set.robot_id);
        if (!frame)
            return frame.error();

        const AttributeReader reader(manifest_path, element);
        Result<fs::path> path = resolveInside(dir, frame->file);
        if (!path)
            return reader.error(path.message());
        if (!fs::exists(*path, ec))
            return reader.error("frame file " + frame->file + " does not exist");
        if (!fs::is_regular_file(*path, ec))
            return reader.error("frame file " + frame->file + " is not a regular file");

        const std::string key = path->lexically_normal().string();
        const auto [it, inserted] = seen_files.emplace(key, element->GetLineNum());
        if (!inserted)
            return reader.error("frame file " + frame->file + " is already listed on line " +
                                std::to_string(it->second));

        set.frames.push_back(std::move(frame).value());
    }
    return set;
}

Status ImageSet::writeManifest() const
{
    if (dir.empty())
        return makeError("image set has no folder to write its manifest to");
    for (std::size_t i = 0; i < frames.size(); ++i)
        if (std::optional<Error> error = validateFrame(frames[i], i))
            return std::move(*error);

    tinyxml2::XMLDocument doc;
    doc.InsertEndChild(doc.NewDeclaration());
    tinyxml2::XMLElement *root = doc.NewElement("imageset");
    doc.InsertEndChild(root);
    root->SetAttribute("version", kVersion);
    root->SetAttribute("field", field_preset.c_str());
    root->SetAttribute("robot", robot_id.c_str());

    for (const FrameInfo &frame : frames) {
        tinyxml2::XMLElement *element = root->InsertNewChildElement("frame");
        element->SetAttribute("file", frame.file.c_str());
        element->SetAttribute("camera", toString(frame.camera).c_str());
        element->SetAttribute("purpose", toString(frame.purpose).c_str());
        element->SetAttribute("format", toString(frame.format).c_str());
        element->SetAttribute("width", frame.width);
        element->SetAttribute("height", frame.height);
        element->SetAttribute("head_yaw_rad", formatDouble(frame.head.yaw_rad).c_str());
        element->SetAttribute("head_pitch_rad", formatDouble(frame.head.pitch_rad).c_str());
        element->SetAttribute("camera_height_mm", formatDouble(frame.camera_height_mm).c_str());
        element->SetAttribute("timestamp_s", formatDouble(frame.timestamp_s).c_str());
        // Only a frame from another robot than the set's names its robot: the common case stays
        // short, and a missing attribute reads back as the set's robot.
        if (!frame.robot_id.empty() && frame.robot_id != robot_id)
            element->SetAttribute("robot", frame.robot_id.c_str());
        if (frame.placement) {
            tinyxml2::XMLElement *placement = element->InsertNewChildElement("placement");
            const Placement &p = frame.placement->placement;
            placement->SetAttribute("x_mm", formatDouble(p.x_mm).c_str());
            placement->SetAttribute("y_mm", formatDouble(p.y_mm).c_str());
            placement->SetAttribute("heading_rad", formatDouble(p.heading_rad).c_str());
            placement->SetAttribute("kind", toString(frame.placement->kind));
        }
    }

    // Temporary file, flush, fsync, rename: a crash or a full disk leaves either the old manifest
    // or the new one, never half of one.
    const fs::path final_path = fs::path(dir) / kManifestName;
    const fs::path temp_path = fs::path(dir) / (std::string(kManifestName) + ".tmp");
    std::FILE *file = std::fopen(temp_path.c_str(), "wb");
    if (!file)
        return makeError(temp_path.string() + ": cannot open for writing");
    const bool printed = doc.SaveFile(file, false) == tinyxml2::XML_SUCCESS;
    const bool flushed = std::fflush(file) == 0 && !std::ferror(file) && syncFile(file);
    const bool closed = std::fclose(file) == 0;
    std::error_code ec;
    if (!printed || !flushed || !closed) {
        fs::remove(temp_path, ec);
        return makeError(temp_path.string() + ": write failed (disk full?)");
    }
    fs::rename(temp_path, final_path, ec);
    if (ec) {
        fs::remove(temp_path, ec);
        return makeError(final_path.string() + ": cannot replace: " + ec.message());
    }
    syncDirectory(fs::path(dir));
    return Status::success();
}

Result<cv::Mat> ImageSet::loadBgr(const FrameInfo &frame) const
{
    if (frame.format == ImageFormat::Yuyv) {
        Result<cv::Mat> yuyv = loadYuyv(frame);
        if (!yuyv)
            return yuyv;
        return yuyvToBgr(*yuyv);
    }

    Result<fs::path> path = resolveInside(dir, frame.file);
    if (!path)
        return makeError((fs::path(dir) / kManifestName).string() + ": " + path.message());
    Result<std::vector<unsigned char>> bytes = readBytes(*path);
    if (!bytes)
        return bytes.error();
    // The format decides the decoder (docs/imageset.md): a JPEG in a "png" frame is an error, and
    // the size the header declares is checked before decoding, so that a small file declaring
    // 30000x30000 is never decoded into gigabytes.
    const ImageFormat found = signatureFormat(*bytes);
    if (found != frame.format)
        return makeError(path->string() + ": manifest says " + toString(frame.format) +
                         ", but the file " +
                         (found == ImageFormat::Yuyv ? std::string("has no PNG or JPEG signature")
                                                     : "is a " + toString(found)));
    if (const std::optional<std::pair<int, int>> size = headerSize(*bytes, frame.format))
        if (size->first != frame.width || size->second != frame.height)
            return makeError(path->string() + " declares " +
                             sizeString(size->first, size->second) + " in its header, manifest "
                             "says " + sizeString(frame.width, frame.height));

    cv::Mat image;
    try {
        // IGNORE_ORIENTATION: the stored pixels are what the camera saw; an EXIF rotation would
        // silently break the pixel <-> head angle relation.
        image = cv::imdecode(*bytes, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
    } catch (const cv::Exception &e) {
        return makeError(path->string() + ": cannot decode as " + toString(frame.format) + ": " +
                         e.what());
    }
    if (image.empty())
        return makeError(path->string() + ": cannot decode as " + toString(frame.format) +
                         " (corrupt or truncated file?)");
    if (image.cols != frame.width || image.rows != frame.height)
        return makeError(path->string() + " is " + sizeString(image.cols, image.rows) +
                         ", manifest says " + sizeString(frame.width, frame.height));
    return image;
}

Result<cv::Mat> ImageSet::loadYuyv(const FrameInfo &frame) const
{
    if (frame.format != ImageFormat::Yuyv) {
        if (frame.width % 2 != 0)
            return makeError(frame.file + ": width " + std::to_string(frame.width) +
                             " is odd and cannot be converted to YUYV");
        Result<cv::Mat> bgr = loadBgr(frame);
        if (!bgr)
            return bgr;
        return bgrToYuyv(*bgr);
    }

    Result<fs::path> path = resolveInside(dir, frame.file);
    if (!path)
        return makeError((fs::path(dir) / kManifestName).string() + ": " + path.message());
    if (frame.width <= 0 || frame.height <= 0 || frame.width % 2 != 0)
        return makeError(path->string() + ": manifest size " +
                         sizeString(frame.width, frame.height) + " is not a valid YUYV size");
    Result<std::vector<unsigned char>> bytes = readBytes(*path);
    if (!bytes)
        return bytes.error();
    const std::size_t expected =
        static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height) * 2;
    if (bytes->size() != expected)
        return makeError(path->string() + " holds " + std::to_string(bytes->size()) +
                         " bytes, manifest says " + sizeString(frame.width, frame.height) +
                         " YUYV (" + std::to_string(expected) + " bytes)");
    cv::Mat image(frame.height, frame.width, CV_8UC2);
    std::copy(bytes->begin(), bytes->end(), image.data);
    return image;
}

// ---- ImageSetWriter -----------------------------------------------------------------------------

Result<ImageSetWriter> ImageSetWriter::create(const std::string &dir,
                                              const std::string &field_preset,
                                              const std::string &robot_id, bool overwrite)
{
    if (dir.empty())
        return makeError("no folder given for the image set");
    const fs::path folder(dir);
    const fs::path manifest = folder / kManifestName;
    const fs::path frames = folder / kFramesDir;
    std::error_code ec;

    if (fs::exists(folder, ec) && !fs::is_directory(folder, ec))
        return makeError(dir + ": exists and is not a folder");
    const bool has_manifest = fs::exists(fs::symlink_status(manifest, ec));
    const bool has_frames = fs::exists(fs::symlink_status(frames, ec));
    if (!overwrite) {
        // A symlinked frames/ would put the frames outside the folder, where read() refuses them.
        if (fs::is_symlink(frames, ec))
            return makeError(frames.string() + ": is a symbolic link; frames must live inside "
                                               "the set's folder");
        if (has_manifest)
            return makeError(manifest.string() +
                             ": the folder already holds an image set; choose another folder or "
                             "overwrite it");
        if (has_frames && !(fs::is_directory(frames, ec) && fs::is_empty(frames, ec)))
            return makeError(frames.string() +
                             ": exists and is not empty; choose another folder or overwrite it");
    } else {
        // Overwriting replaces the set: the old manifest goes first, so that an interrupted new
        // write can never be read as the old set with some of its frames replaced. Other files
        // (truth.xml belongs to the simulator) are left alone.
        fs::remove(manifest, ec);
        if (ec)
            return makeError(manifest.string() + ": cannot remove: " + ec.message());
        fs::remove_all(frames, ec);
        if (ec)
            return makeError(frames.string() + ": cannot remove: " + ec.message());
    }
    fs::create_directories(frames, ec);
    if (ec)
        return makeError(frames.string() + ": cannot create: " + ec.message());

    ImageSetWriter writer;
    writer.m_set.dir = dir;
    writer.m_set.field_preset = field_preset;
    writer.m_set.robot_id = robot_id;
    return writer;
}

Status ImageSetWriter::addFrame(FrameInfo info, const cv::Mat &image)
{
    const std::size_t index = m_set.frames.size();
    char name[32];
    std::snprintf(name, sizeof name, "%04zu%s", index, extensionOf(info.format));
    info.file = std::string(kFramesDir) + "/" + name;
    const std::string where = "frame " + std::to_string(index) + " (" + info.file + "): ";

    if (image.empty())
        return makeError(where + "image is empty");
    const bool raw = info.format == ImageFormat::Yuyv;
    const int expected_type = raw ? CV_8UC2 : CV_8UC3;
    if (image.type() != expected_type)
        return makeError(where + "format " + toString(info.format) + " needs a " +
                         (raw ? "YUYV CV_8UC2" : "BGR CV_8UC3") + " image, got " +
                         cv::typeToString(image.type()));
    if (raw && image.cols % 2 != 0)
        return makeError(where + "YUYV needs an even width, got " + std::to_string(image.cols));

    info.width = image.cols;
    info.height = image.rows;
    if (info.robot_id.empty())
        info.robot_id = m_set.robot_id;
    if (std::optional<Error> error = validateFrame(info, index))
        return std::move(*error);

    const fs::path path = fs::path(m_set.dir) / info.file;
    if (raw) {
        const cv::Mat continuous = image.isContinuous() ? image : image.clone();
        const Status written = writeBytes(path, continuous.data, continuous.total() * 2);
        if (!written)
            return written;
    } else {
        std::vector<unsigned char> encoded;
        try {
            const std::vector<int> params = info.format == ImageFormat::Jpeg
                                                ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 95}
                                                : std::vector<int>{};
            if (!cv::imencode(extensionOf(info.format), image, encoded, params))
                return makeError(where + "cannot encode as " + toString(info.format));
        } catch (const cv::Exception &e) {
            return makeError(where + "cannot encode as " + toString(info.format) + ": " +
                             e.what());
        }
        const Status written = writeBytes(path, encoded.data(), encoded.size());
        if (!written)
            return written;
    }
    m_set.frames.push_back(std::move(info));
    return Status::success();
}

Result<ImageSet> ImageSetWriter::finish()
{
    const Status written = m_set.writeManifest();
    if (!written)
        return makeError(written.message());
    return m_set;
}

// ---- summary ------------------------------------------------------------------------------------

ImageSetSummary summarize(const ImageSet &set, bool decode_frames)
{
    ImageSetSummary summary;
    summary.frames = set.frames.size();
    std::error_code ec;
    summary.has_truth = fs::is_regular_file(fs::path(set.dir) / kTruthName, ec);

    bool first = true;
    for (std::size_t i = 0; i < set.frames.size(); ++i) {
        const FrameInfo &frame = set.frames[i];
        ++summary.per_camera_purpose[toString(frame.camera)][toString(frame.purpose)];
        ++summary.sizes[sizeString(frame.width, frame.height)];
        ++summary.formats[toString(frame.format)];
        if (first) {
            summary.min_pitch_rad = summary.max_pitch_rad = frame.head.pitch_rad;
            summary.min_yaw_rad = summary.max_yaw_rad = frame.head.yaw_rad;
            first = false;
        } else {
            summary.min_pitch_rad = std::min(summary.min_pitch_rad, frame.head.pitch_rad);
            summary.max_pitch_rad = std::max(summary.max_pitch_rad, frame.head.pitch_rad);
            summary.min_yaw_rad = std::min(summary.min_yaw_rad, frame.head.yaw_rad);
            summary.max_yaw_rad = std::max(summary.max_yaw_rad, frame.head.yaw_rad);
        }
        if (decode_frames) {
            // Raw frames are checked in their own format: no conversion needed to find a problem.
            const Result<cv::Mat> loaded =
                frame.format == ImageFormat::Yuyv ? set.loadYuyv(frame) : set.loadBgr(frame);
            if (!loaded)
                summary.problems.push_back("frame " + std::to_string(i) + " (" + frame.file +
                                           "): " + loaded.message());
        }
    }
    return summary;
}

} // namespace hm
