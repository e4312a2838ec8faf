/* drl-track: the overhead-camera tracker program (thin main over drl_track). See --help. */
#include <sys/stat.h>
#include <sys/time.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <lcm/lcm.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "track/track.h"
#include "track/track_lcm.h"

namespace {

const char *USAGE =
    "usage: drl-track --config FILE.yml SOURCE [options]\n"
    "       drl-track --calibrate OUT.yml SOURCE [--camera-height M] [--config BASE.yml]\n"
    "Finds the robot (front and back colour patches) and the ball in overhead camera frames and\n"
    "publishes drl.track_t (field frame of sim/field.h: m, rad) on LCM channel DRL_TRACK.\n"
    "Source (exactly one):\n"
    "  --device /dev/videoN  a V4L2 camera (asks for the config's image size)\n"
    "  --video FILE          a video file (e.g. drl-camera --out)\n"
    "  --image FILE          one still image (PNG, JPEG)\n"
    "  --lcm-in URL          drl.image_t messages on LCM (\"\" = LCM's default URL), e.g.\n"
    "                        udpm://239.255.76.67:7667?ttl=0 or file:///x.lcmlog?speed=0\n"
    "  --image-channel NAME  channel of --lcm-in (default DRL_IMAGE)\n"
    "Output:\n"
    "  --lcm-out URL         where to publish (default: the --lcm-in URL, else LCM's default)\n"
    "  --track-channel NAME  channel (default DRL_TRACK)\n"
    "  --no-publish          do not publish (e.g. with --print)\n"
    "  --print               one CSV line per frame on stdout: seq,utime,robot_seen,x,y,theta,\n"
    "                        ball_seen,x,y\n"
    "Calibration:\n"
    "  --calibrate OUT.yml   find the field's corners in the first frame of the source (the\n"
    "                        field should be empty), write a config and exit; thresholds and\n"
    "                        heights come from --config BASE.yml if given, else defaults\n"
    "  --camera-height M     camera centre above the carpet, m (default 2.0)\n"
    "Other:\n"
    "  --max-frames N        stop after N frames\n"
    "  --threads N           OpenCV threads (default 1: the tracker is single-threaded)\n"
    "  --quiet               no statistics at the end\n"
    "  -h, --help            this text\n"
    "Exit status: 0 ok, 1 run-time error (source, config), 2 usage error.\n";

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

void print_result(int32_t seq, int64_t utime, const track_result_t &r)
{
    std::printf("%d,%lld,%d,%.5f,%.5f,%.5f,%d,%.5f,%.5f\n", seq, (long long)utime, r.robot_seen,
                r.robot.x, r.robot.y, r.robot.theta, r.ball_seen, r.ball.x, r.ball.y);
}

/* Opens a V4L2 device, video or image; false with a message saying why not. */
bool open_capture(const std::string &kind, const std::string &path, const track_config_t &cfg,
                  cv::VideoCapture *cap, std::string *why)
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

}  // namespace

int main(int argc, char **argv)
{
    std::string config_path, calibrate_out, device, video, image, image_channel = "DRL_IMAGE";
    std::string track_channel = "DRL_TRACK", lcm_in, lcm_out;
    bool have_lcm_in = false, have_lcm_out = false, publish = true, print = false, quiet = false;
    double camera_height = 2.0;
    long max_frames = -1;
    int threads = 1;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        auto need = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "drl-track: %s needs a value (see --help)\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        auto number = [&]() -> double {
            std::string s = need();
            char *end;
            errno = 0;
            double v = std::strtod(s.c_str(), &end);
            if (errno || end == s.c_str() || *end) {
                std::fprintf(stderr, "drl-track: %s: not a number: '%s'\n", a.c_str(), s.c_str());
                std::exit(2);
            }
            return v;
        };
        if (a == "-h" || a == "--help") {
            std::fputs(USAGE, stdout);
            return 0;
        } else if (a == "--config") {
            config_path = need();
        } else if (a == "--calibrate") {
            calibrate_out = need();
        } else if (a == "--camera-height") {
            camera_height = number();
        } else if (a == "--device") {
            device = need();
        } else if (a == "--video") {
            video = need();
        } else if (a == "--image") {
            image = need();
        } else if (a == "--lcm-in") {
            lcm_in = need();
            have_lcm_in = true;
        } else if (a == "--image-channel") {
            image_channel = need();
        } else if (a == "--lcm-out") {
            lcm_out = need();
            have_lcm_out = true;
        } else if (a == "--track-channel") {
            track_channel = need();
        } else if (a == "--no-publish") {
            publish = false;
        } else if (a == "--print") {
            print = true;
        } else if (a == "--max-frames") {
            max_frames = (long)number();
        } else if (a == "--threads") {
            threads = (int)number();
        } else if (a == "--quiet") {
            quiet = true;
        } else {
            std::fprintf(stderr, "drl-track: unknown option '%s' (see --help)\n", a.c_str());
            return 2;
        }
    }
    int nsrc = !device.empty() + !video.empty() + !image.empty() + have_lcm_in;
    if (nsrc != 1) {
        std::fprintf(stderr, "drl-track: give exactly one source: --device, --video, --image or "
                             "--lcm-in (see --help)\n");
        return 2;
    }
    if (calibrate_out.empty() && config_path.empty()) {
        std::fprintf(stderr, "drl-track: --config FILE.yml is required (make one with "
                             "--calibrate; config/track-sim.yml fits drl-camera)\n");
        return 2;
    }
    cv::setNumThreads(threads);

    track_config_t cfg = track_default_config();
    std::string why;
    if (!config_path.empty()) {
        int st = track_config_load(config_path.c_str(), &cfg, &why);
        if (st != TRACK_OK)
            return die("bad config: " + why);
    }

    /* Frames from a capture (device, video, image) or from LCM. */
    cv::VideoCapture cap;
    cv::Mat still;
    lcm_t *lin = nullptr, *lout = nullptr;
    if (!device.empty() && !open_capture("device", device, cfg, &cap, &why))
        return die(why);
    if (!video.empty() && !open_capture("video", video, cfg, &cap, &why))
        return die(why);
    if (!image.empty()) {
        struct stat st;
        if (stat(image.c_str(), &st) != 0)
            return die("no such file: " + image);
        still = cv::imread(image, cv::IMREAD_COLOR);
        if (still.empty())
            return die(image + " is not an image this OpenCV can read");
    }
    if (have_lcm_in) {
        lin = lcm_create(lcm_in.empty() ? nullptr : lcm_in.c_str());
        if (!lin)
            return die("cannot open LCM '" + lcm_in + "' for input");
    }

    if (!calibrate_out.empty()) {
        cv::Mat frame;
        if (!still.empty()) {
            frame = still;
        } else if (cap.isOpened()) {
            if (!cap.read(frame) || frame.empty())
                return die("the source gave no frame to calibrate on");
        } else {
            /* First well-formed drl.image_t on the channel. */
            struct grab_t {
                cv::Mat frame;
                std::string err;
            } g;
            auto h = [](const lcm_recv_buf_t *rb, const char *, void *u) {
                grab_t *gp = static_cast<grab_t *>(u);
                drl_image_t m;
                cv::Mat v;
                if (track_image_view(rb->data, rb->data_size, &m, &gp->err) == TRACK_OK &&
                    track_image_from_msg(&m, &v, &gp->err) == TRACK_OK)
                    v.copyTo(gp->frame);
            };
            lcm_subscription_t *s = lcm_subscribe(lin, image_channel.c_str(), h, &g);
            for (int k = 0; k < 50 && g.frame.empty(); k++)
                if (lcm_handle_timeout(lin, 200) < 0)
                    break;
            lcm_unsubscribe(lin, s);
            if (g.frame.empty())
                return die("no well-formed drl.image_t on " + image_channel +
                           (g.err.empty() ? "" : " (last: " + g.err + ")"));
            frame = g.frame;
        }
        int st = track_calibrate(frame, camera_height, &cfg, &why);
        if (st != TRACK_OK)
            return die("calibration failed: " + why);
        st = track_config_save(calibrate_out.c_str(), &cfg, &why);
        if (st != TRACK_OK)
            return die(why);
        std::fprintf(stderr,
                     "drl-track: wrote %s: corners (%.2f, %.2f) (%.2f, %.2f) (%.2f, %.2f) "
                     "(%.2f, %.2f) px, camera at (%.3f, %.3f, %.3f) m\n",
                     calibrate_out.c_str(), cfg.corners_px[0][0], cfg.corners_px[0][1],
                     cfg.corners_px[1][0], cfg.corners_px[1][1], cfg.corners_px[2][0],
                     cfg.corners_px[2][1], cfg.corners_px[3][0], cfg.corners_px[3][1],
                     cfg.camera_xyz[0], cfg.camera_xyz[1], cfg.camera_xyz[2]);
        if (lin)
            lcm_destroy(lin);
        return 0;
    }

    if (publish) {
        if (!have_lcm_out && have_lcm_in) {
            lout = lin;
        } else {
            lout = lcm_create(lcm_out.empty() ? nullptr : lcm_out.c_str());
            if (!lout)
                return die("cannot open LCM '" + lcm_out + "' for output (use --no-publish to "
                           "only --print)");
        }
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);

    track_tracker_t tracker(cfg);
    track_runner_t runner(&tracker, lout, track_channel.c_str());
    track_result_t res;
    auto t0 = std::chrono::steady_clock::now();
    int64_t last_malformed = 0;
    auto report_malformed = [&]() {
        if (runner.counts().malformed != last_malformed && !quiet)
            std::fprintf(stderr, "drl-track: dropped a malformed frame: %s\n",
                         runner.last_error().c_str());
        last_malformed = runner.counts().malformed;
    };
    auto done = [&]() {
        return g_stop || (max_frames >= 0 &&
                          runner.counts().processed + runner.counts().malformed >= max_frames);
    };
    if (lin) {
        struct ctx_t {
            track_runner_t *runner;
            bool print;
        } ctx = {&runner, print};
        auto h = [](const lcm_recv_buf_t *rb, const char *, void *u) {
            ctx_t *c = static_cast<ctx_t *>(u);
            track_result_t r;
            drl_image_t m;
            std::string e;
            int st = c->runner->on_image_bytes(rb->data, rb->data_size, &r);
            if (st == TRACK_OK && c->print &&
                track_image_view(rb->data, rb->data_size, &m, &e) == TRACK_OK)
                print_result(m.seq, m.utime, r);
        };
        lcm_subscription_t *s = lcm_subscribe(lin, image_channel.c_str(), h, &ctx);
        while (!done()) {
            int st = lcm_handle_timeout(lin, 200);
            if (st < 0)
                break;  /* end of a log file, or the provider failed */
            report_malformed();
        }
        lcm_unsubscribe(lin, s);
    } else {
        cv::Mat frame;
        int32_t seq = 0;
        while (!done()) {
            int64_t utime;
            if (!still.empty()) {
                if (seq > 0)
                    break;
                frame = still;
                utime = 0;
            } else {
                if (!cap.read(frame) || frame.empty()) {
                    if (seq == 0)
                        return die("the source gave no frames");
                    break;
                }
                utime = !video.empty() ? (int64_t)(cap.get(cv::CAP_PROP_POS_MSEC) * 1000.0)
                                       : now_us();
            }
            if (runner.on_frame(frame, utime, seq, &res) == TRACK_OK && print)
                print_result(seq, utime, res);
            report_malformed();
            seq++;
        }
    }
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const track_counts_t &c = runner.counts();
    if (!quiet) {
        double n = c.processed > 0 ? (double)c.processed : 1.0;
        std::fprintf(stderr,
                     "drl-track: %lld frames processed (%.1f per s), %lld malformed, %lld "
                     "dropped; robot seen in %.1f%%, ball in %.1f%%\n",
                     (long long)c.processed, secs > 0 ? c.processed / secs : 0.0,
                     (long long)c.malformed, (long long)c.dropped, 100.0 * c.robot_seen / n,
                     100.0 * c.ball_seen / n);
    }
    if (lout && lout != lin)
        lcm_destroy(lout);
    if (lin)
        lcm_destroy(lin);
    if (c.processed == 0 && c.malformed > 0)
        return die("no frame could be used: " + runner.last_error());
    return 0;
}
