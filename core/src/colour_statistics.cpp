#include "hm/core/colour_statistics.h"

#include "hm/core/segmentation.h"

#include <filesystem>

namespace hm {

Result<ColourStatistics> colourStatistics(const std::vector<ImageSet> &sets, const ColourLut &lut,
                                          const std::function<void(int, int)> &progress)
{
    std::vector<std::pair<const ImageSet *, const FrameInfo *>> frames;
    for (const ImageSet &s : sets)
        for (const FrameInfo &f : s.frames)
            if (f.purpose == Purpose::Colour)
                frames.emplace_back(&s, &f);
    if (frames.empty())
        for (const ImageSet &s : sets)
            for (const FrameInfo &f : s.frames)
                frames.emplace_back(&s, &f);
    if (frames.empty())
        return makeError("colour statistics: the sets hold no frames");

    const int n_classes = lut.classes().size();
    std::vector<double> counts(std::size_t(n_classes), 0.0);
    ColourStatistics out;
    cv::Mat classes;
    double total = 0.0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const auto &[set, info] = frames[i];
        auto yuyv = set->loadYuyv(*info);
        if (!yuyv)
            return yuyv.error();
        const Status st = classifyFrame(lut, *yuyv, Resolution::Half, classes);
        if (!st)
            return makeError((std::filesystem::path(set->dir) / info->file).string() + ": " +
                             st.message());
        std::vector<double> frame_counts(std::size_t(n_classes), 0.0);
        for (int r = 0; r < classes.rows; ++r) {
            const ClassId *row = classes.ptr<ClassId>(r);
            for (int c = 0; c < classes.cols; ++c)
                if (row[c] < n_classes)
                    frame_counts[row[c]] += 1.0;
        }
        const double n = double(classes.total());
        for (int k = 0; k < n_classes; ++k)
            counts[std::size_t(k)] += frame_counts[std::size_t(k)];
        total += n;
        const double unknown = frame_counts[kUnknownClass] / n;
        if (out.frames == 0 || unknown > out.worst_frame_unknown_share) {
            out.worst_frame_unknown_share = unknown;
            out.worst_frame = (std::filesystem::path(set->dir) / info->file).string();
        }
        ++out.frames;
        if (progress)
            progress(int(i + 1), int(frames.size()));
    }
    for (int k = 0; k < n_classes; ++k)
        out.classes.push_back({lut.classes().at(ClassId(k)).name, counts[std::size_t(k)] / total});
    out.unknown_share = counts[kUnknownClass] / total;
    return out;
}

} // namespace hm
