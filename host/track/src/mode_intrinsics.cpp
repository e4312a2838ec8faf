/* drl-track --calibrate-intrinsics: the camera's intrinsics from frames of a chessboard (a
 * folder of images or a video), written as OpenCV calibration YAML (see drl_track.h). */
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "drl_track.h"
#include "track/track_calibrate.h"
#include "track/track_config.h"

namespace {

/* The chessboard frames: a folder's images, or up to 60 frames spread evenly over a video (of
 * its first --max-frames). Returns 0, or 1 after saying why. */
int read_board_frames(const track_options_t &o, std::vector<cv::Mat> *frames)
{
    std::string why;
    if (!o.images_dir.empty()) {
        std::vector<std::string> names;
        if (!list_images(o.images_dir, &names, &why))
            return die(why);
        for (const std::string &n : names) {
            cv::Mat m = cv::imread(n, cv::IMREAD_COLOR);
            if (m.empty())
                return die(n + " is not an image this OpenCV can read");
            frames->push_back(m);
        }
        return 0;
    }
    cv::VideoCapture vc;
    struct stat st;
    if (stat(o.video.c_str(), &st) != 0)
        return die("no such file: " + o.video);
    if (!vc.open(o.video, cv::CAP_FFMPEG))
        return die(o.video + " is not a video (or not in a format this OpenCV can read)");
    std::vector<cv::Mat> all;
    cv::Mat f;
    while (vc.read(f) && !f.empty() && (o.max_frames < 0 || (long)all.size() < o.max_frames))
        all.push_back(f.clone());
    const size_t step = std::max<size_t>(1, all.size() / 60);
    for (size_t i = 0; i < all.size(); i += step)
        frames->push_back(all[i]);
    return 0;
}

}  // namespace

int mode_intrinsics(const track_options_t &o)
{
    std::vector<cv::Mat> frames;
    if (read_board_frames(o, &frames) != 0)
        return 1;
    std::string why;
    track_camera_t k{};
    double rms = 0;
    int used = 0;
    if (track_calibrate_intrinsics(frames, o.board_cols, o.board_rows, o.square, &k, &rms, &used,
                                   &why) != TRACK_OK)
        return die("intrinsics calibration failed: " + why);
    if (track_intrinsics_save(o.intr_out.c_str(), k, frames[0].cols, frames[0].rows, rms,
                              &why) != TRACK_OK)
        return die(why);
    std::printf("drl-track: chessboard found in %d of %zu frames; RMS reprojection error "
                "%.3f px; fx %.2f fy %.2f cx %.2f cy %.2f; k1 %.5f k2 %.5f p1 %.5f p2 %.5f "
                "k3 %.5f; wrote %s\n",
                used, frames.size(), rms, k.fx, k.fy, k.cx, k.cy, k.dist[0], k.dist[1],
                k.dist[2], k.dist[3], k.dist[4], o.intr_out.c_str());
    return 0;
}
