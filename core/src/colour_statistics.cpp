#include "hm/core/colour_statistics.h"

#include "hm/core/parallel.h"
#include "hm/core/segmentation.h"

#include <atomic>
#include <mutex>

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
    // Each frame is classified on its own (in parallel) and the counts are summed in frame order,
    // so the statistic does not depend on the thread count.
    struct FrameCount {
        std::vector<double> counts;
        double pixels = 0.0;
        std::string error;
    };
    std::vector<FrameCount> per_frame(frames.size());
    std::atomic<int> finished{0};
    std::mutex progress_mutex;
    parallelFor(int(frames.size()), [&](int i) {
        const auto &[set, info] = frames[std::size_t(i)];
        FrameCount &fc = per_frame[std::size_t(i)];
        auto yuyv = set->loadYuyv(*info);
        if (!yuyv) {
            fc.error = yuyv.message();
            return;
        }
        cv::Mat classes;
        const Status st = classifyFrame(lut, *yuyv, Resolution::Half, classes);
        if (!st) {
            fc.error = (std::filesystem::path(set->dir) / info->file).string() + ": " + st.message();
            return;
        }
        fc.counts.assign(std::size_t(n_classes), 0.0);
        for (int r = 0; r < classes.rows; ++r) {
            const ClassId *row = classes.ptr<ClassId>(r);
            for (int c = 0; c < classes.cols; ++c)
                if (row[c] < n_classes)
                    fc.counts[row[c]] += 1.0;
        }
        fc.pixels = double(classes.total());
        const int done = ++finished;
        if (progress) {
            std::lock_guard<std::mutex> lock(progress_mutex);
            progress(done, int(frames.size()));
        }
    });

    ColourStatistics out;
    std::vector<double> counts(std::size_t(n_classes), 0.0);
    double total = 0.0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const FrameCount &fc = per_frame[i];
        if (!fc.error.empty())
            return makeError(fc.error);
        for (int k = 0; k < n_classes; ++k)
            counts[std::size_t(k)] += fc.counts[std::size_t(k)];
        total += fc.pixels;
        const double unknown = fc.counts[kUnknownClass] / fc.pixels;
        if (out.frames == 0 || unknown > out.worst_frame_unknown_share) {
            out.worst_frame_unknown_share = unknown;
            out.worst_frame = (std::filesystem::path(frames[i].first->dir) / frames[i].second->file).string();
        }
        ++out.frames;
    }
    for (int k = 0; k < n_classes; ++k)
        out.classes.push_back({lut.classes().at(ClassId(k)).name, counts[std::size_t(k)] / total});
    out.unknown_share = counts[kUnknownClass] / total;
    return out;
}

} // namespace hm
