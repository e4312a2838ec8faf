/* What drl-track's modes share: frames in (captures, the JPEG frames of a video,
 * stills, image folders), results out (--print, --csv), messages (see drl_track.h). */
#include <dirent.h>
#include <sys/stat.h>
#include <sys/time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "drl_track.h"
#include "track/track_jpeg.h"

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int64_t now_us()
{
    struct timeval tv;
    gettimeofday(&tv, nullptr);
    return (int64_t)tv.tv_sec * 1000000 + tv.tv_usec;
}

int die(const std::string &msg)
{
    std::fprintf(stderr, "drl-track: %s\n", msg.c_str());
    return 1;
}

const char *const PRINT_HEADER = "seq,utime,robot_seen,x,y,theta,ball_seen,ball_x,ball_y\n";
const char *const CSV_HEADER = "frame,utime,robot_x,robot_y,robot_theta,robot_seen,ball_x,"
                               "ball_y,ball_seen,front_area_px,back_area_px,ball_area_px\n";

void csv_result(FILE *f, int32_t seq, int64_t utime, const track_result_t &r)
{
    std::fprintf(f, "%d,%lld,%.5f,%.5f,%.5f,%d,%.5f,%.5f,%d,%.1f,%.1f,%.1f\n", seq,
                 (long long)utime, r.robot.x, r.robot.y, r.robot.theta, r.robot_seen, r.ball.x,
                 r.ball.y, r.ball_seen, r.front_area_px, r.back_area_px, r.ball_area_px);
}

void print_result(int32_t seq, int64_t utime, const track_result_t &r)
{
    std::printf("%d,%lld,%d,%.5f,%.5f,%.5f,%d,%.5f,%.5f\n", seq, (long long)utime, r.robot_seen,
                r.robot.x, r.robot.y, r.robot.theta, r.ball_seen, r.ball.x, r.ball.y);
}

bool list_images(const std::string &dir, std::vector<std::string> *out, std::string *why)
{
    DIR *d = opendir(dir.c_str());
    if (!d) {
        *why = "cannot read folder " + dir + " (" + std::strerror(errno) + ")";
        return false;
    }
    while (struct dirent *e = readdir(d)) {
        std::string n = e->d_name, low = n;
        std::transform(low.begin(), low.end(), low.begin(), ::tolower);
        auto ends = [&](const char *x) {
            size_t k = std::strlen(x);
            return low.size() > k && low.compare(low.size() - k, k, x) == 0;
        };
        if (ends(".png") || ends(".jpg") || ends(".jpeg") || ends(".bmp"))
            out->push_back(dir + "/" + n);
    }
    closedir(d);
    std::sort(out->begin(), out->end());
    if (out->empty()) {
        *why = "no images (.png, .jpg, .jpeg, .bmp) in " + dir;
        return false;
    }
    return true;
}

bool open_capture(const std::string &kind, const std::string &path, const track_config_t &cfg,
                  bool need_size, cv::VideoCapture *cap, std::string *why)
{
    struct stat st;
    if (stat(path.c_str(), &st) != 0) {
        *why = (kind == "device" ? "no such device: " : "no such file: ") + path + " (" +
               std::strerror(errno) + ")";
        return false;
    }
    if (kind == "device") {
        if (!S_ISCHR(st.st_mode)) {
            *why = path + " is not a video device (not a character device)";
            return false;
        }
        if (!cap->open(path, cv::CAP_V4L2)) {
            *why = "cannot open camera " + path + " (busy, no permission, or not a V4L2 capture device)";
            return false;
        }
        cap->set(cv::CAP_PROP_FRAME_WIDTH, cfg.width);
        cap->set(cv::CAP_PROP_FRAME_HEIGHT, cfg.height);
        /* A camera without that mode gives another size; every frame would then be dropped as
         * malformed. Say so once, before tracking. (0: the driver does not say.) */
        const int gw = (int)cap->get(cv::CAP_PROP_FRAME_WIDTH),
                  gh = (int)cap->get(cv::CAP_PROP_FRAME_HEIGHT);
        if (need_size && gw > 0 && gh > 0 && (gw != cfg.width || gh != cfg.height)) {
            *why = "camera " + path + " gives " + std::to_string(gw) + " x " + std::to_string(gh) +
                   " frames, not the config's " + std::to_string(cfg.width) + " x " +
                   std::to_string(cfg.height) + " (it has no such mode: calibrate a still "
                   "frame of the size it gives, e.g. v4l2-ctl --list-formats-ext shows them)";
            return false;
        }
        return true;
    }
    if (!S_ISREG(st.st_mode)) {
        *why = path + " is not a regular file";
        return false;
    }
    if (!cap->open(path, cv::CAP_FFMPEG)) {
        *why = path + " is not a video (or not in a format this OpenCV can read)";
        return false;
    }
    return true;
}

void frame_source_t::start(cv::VideoCapture *cap, const std::string &video)
{
    cap_ = cap;
    if (video.empty() || !cap->set(cv::CAP_PROP_FORMAT, -1))
        return;
    if (cap->read(packet_) && packet_.total() * packet_.elemSize() > 3 &&
        packet_.data[0] == 0xFF && packet_.data[1] == 0xD8 && packet_.data[2] == 0xFF) {
        raw_jpeg_ = pending_ = true;
        return;
    }
    cap->open(video, cv::CAP_FFMPEG); /* not JPEG frames: from the start, decoded */
}
int frame_source_t::next(cv::Mat *frame, std::string *why)
{
    why->clear();
    if (!raw_jpeg_)
        return cap_->read(*frame) && !frame->empty() ? 1 : 0;
    if (!pending_ && (!cap_->read(packet_) || packet_.empty()))
        return 0;
    pending_ = false;
    return track_jpeg_decode(packet_.data, packet_.total() * packet_.elemSize(), frame, why) ==
                   TRACK_OK
               ? 1
               : -1;
}


int64_t frame_source_t::video_utime() const
{
    /* A reader that knows no time (a still image under a video's name gives -3.7e23 ms)
     * gives 0, not a conversion out of int64's range. */
    const double max_us = 9.2e18;
    if (!raw_jpeg_) {
        const double us = cap_->get(cv::CAP_PROP_POS_MSEC) * 1000.0;
        return std::isfinite(us) && us > 0 && us < max_us ? (int64_t)us : 0;
    }
    const double fps = cap_->get(cv::CAP_PROP_FPS);
    const double index = cap_->get(cv::CAP_PROP_POS_FRAMES) - 1;
    const double us = fps > 0 && index > 0 ? index * 1e6 / fps : 0.0;
    return std::isfinite(us) && us < max_us ? (int64_t)std::llround(us) : 0;
}

std::string command_line(int argc, char **argv)
{
    const char *slash = std::strrchr(argv[0], '/');
    std::string out = slash ? slash + 1 : argv[0];
    for (int i = 1; i < argc; i++) {
        const std::string a = argv[i];
        out += ' ';
        if (a.find_first_of(" \t'\"\\$") == std::string::npos && !a.empty()) {
            out += a;
            continue;
        }
        out += '\'';
        for (char ch : a)
            out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
        out += '\'';
    }
    return out;
}


int open_inputs(const track_options_t &o, const track_config_t &cfg, track_inputs_t *in)
{
    std::string why;
    /* Calibration takes the size the camera gives; tracking needs the config's. */
    if (!o.device.empty() &&
        !open_capture("device", o.device, cfg, o.calibrate_out.empty(), &in->cap, &why))
        return die(why);
    if (!o.video.empty() && !open_capture("video", o.video, cfg, false, &in->cap, &why))
        return die(why);
    if (in->cap.isOpened())
        in->source.start(&in->cap, o.video);
    if (!o.image.empty()) {
        struct stat st;
        if (stat(o.image.c_str(), &st) != 0)
            return die("no such file: " + o.image);
        in->still = cv::imread(o.image, cv::IMREAD_COLOR);
        if (in->still.empty())
            return die(o.image + " is not an image this OpenCV can read");
    }
    if (o.have_lcm_in) {
        in->lin = lcm_create(o.lcm_in.empty() ? nullptr : o.lcm_in.c_str());
        if (!in->lin)
            return die("cannot open LCM '" + o.lcm_in + "' for input");
    }
    return 0;
}
