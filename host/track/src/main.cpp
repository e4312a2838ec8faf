/* drl-track: the overhead-camera tracker program (thin main over drl_track). See --help. */
#include <dirent.h>
#include <getopt.h>
#include <sys/stat.h>
#include <sys/time.h>

#include <algorithm>
#include <vector>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>

#include <lcm/lcm.h>
#include <opencv2/core.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli/io.h"
#include "cli/cli.h"
#include "drl_channels.h"
#include "track/track_calibrate.h"
#include "track/track_colours.h"
#include "track/track_config.h"
#include "track/track_jpeg.h"
#include "track/track_tracker.h"
#include "track/track_lcm.h"

namespace {

const char *USAGE =
    "usage: drl-track --config FILE.yml SOURCE [options]           track and publish\n"
    "       drl-track --calibrate OUT.yml SOURCE [calibration options]\n"
    "       drl-track --sample-colours --config CAL.yml SOURCE --out OUT.yml\n"
    "       drl-track --check CONFIG.yml IMAGE [--png OUT.png]\n"
    "       drl-track --calibrate-intrinsics OUT.yml (--video FILE | --images DIR)\n"
    "                 --chessboard COLSxROWS --square M\n"
    "Finds the robot (front and back colour patches) and the ball in overhead camera frames and\n"
    "publishes drl.track_t (field frame of sim/field.h: m, rad) on LCM channel " DRL_CHANNEL_TRACK ".\n"
    "Source (exactly one):\n"
    "  --device /dev/videoN  a V4L2 camera (asks for the config's image size)\n"
    "  --video FILE          a video file (e.g. drl-camera --out)\n"
    "  --image FILE          one still image (PNG, JPEG)\n"
    "  --images DIR          the images (.png, .jpg, .jpeg, .bmp) in a folder, in name order\n"
    "  --lcm-in URL          drl.image_t messages on LCM (\"\" = LCM's default URL), e.g.\n"
    "                        udpm://239.255.76.67:7667?ttl=0 or file:///x.lcmlog?speed=0\n"
    "  --image-channel NAME  channel of --lcm-in (default " DRL_CHANNEL_IMAGE ")\n"
    "Output:\n"
    "  --lcm-out URL         where to publish (default: the --lcm-in URL, else LCM's default)\n"
    "  --track-channel NAME  channel (default " DRL_CHANNEL_TRACK ")\n"
    "  --no-publish          do not publish (e.g. with --print)\n"
    "  --print               CSV on stdout, a header line then one line per frame:\n"
    "                        seq,utime,robot_seen,x,y,theta,ball_seen,ball_x,ball_y\n"
    "  --csv FILE            CSV file: frame,utime,robot_x,robot_y,robot_theta,robot_seen,\n"
    "                        ball_x,ball_y,ball_seen,front_area_px,back_area_px,ball_area_px\n"
    "Calibration (one still frame of the field; see host/track/README.md):\n"
    "  --calibrate OUT.yml   find the field in the first frame of the source, fit the camera\n"
    "                        (pose; focal length, k1, k2 too without --intrinsics), write a\n"
    "                        config and exit; colours, heights and thresholds come from\n"
    "                        --config BASE.yml if given, else defaults\n"
    "  --intrinsics FILE     the camera's intrinsics: OpenCV calibration YAML (camera_matrix,\n"
    "                        distortion_coefficients) or ROS camera_info YAML\n"
    "  --camera-height M     camera height above the carpet, 0.2..20 m, a prior for the\n"
    "                        self-calibration (default: 2.0 m, held loosely)\n"
    "  --tangential          self-calibration also fits the tangential distortion p1, p2 (a\n"
    "                        lens off-centre or tilted on its sensor; default: p1 = p2 = 0)\n"
    "  --corners LIST        u0,v0,u1,v1,u2,v2,u3,v3: the field corners in pixels (centres of\n"
    "                        the border lines), field corners (-L/2,-W/2), (+L/2,-W/2),\n"
    "                        (+L/2,+W/2), (-L/2,+W/2): the right end of the own goal line seen\n"
    "                        from above first, then counter-clockwise (the goal is between the\n"
    "                        second and third); instead of finding the border\n"
    "  --click               click the four corners in that order in a window (needs a display)\n"
    "  --sample-colours      also learn the HSV windows of the front patch, back patch and ball\n"
    "                        from the frame (robot facing the goal, ball apart, both on the\n"
    "                        field); with --calibrate into OUT.yml, else into --out\n"
    "  --colours-at LIST     fu,fv,bu,bv,au,av: pixels on the front patch, the back patch and\n"
    "                        the ball, for --sample-colours instead of its search (the robot\n"
    "                        may then face any way)\n"
    "  --click-colours       click those three in a window instead (needs a display)\n"
    "  --out FILE.yml        where --sample-colours without --calibrate writes\n"
    "  --check CONFIG.yml    draw the config's field lines, the border samples, the blobs and\n"
    "                        poses on IMAGE into a PNG and print the field points' error in mm\n"
    "  --png FILE.png        the --check picture (default: IMAGE's name + _check.png)\n"
    "Intrinsics from a chessboard:\n"
    "  --calibrate-intrinsics OUT.yml  write OpenCV calibration YAML, print the RMS error\n"
    "  --chessboard COLSxROWS  inner corners of the printed board, 3..50 each (e.g. 9x6)\n"
    "  --square M            side of a square, 0.001..1 m\n"
    "Other:\n"
    "  --max-frames N        stop after N frames, 0..10^12\n"
    "  --threads N           OpenCV threads, 1..64 (default 1: the tracker is single-threaded)\n"
    "  --quiet               no statistics at the end\n"
    "  -h, --help            this text\n"
    "Exit status: 0 ok, 1 run-time error (source, config, calibration), 2 usage error.\n";

const char *PROG = "drl-track";

[[noreturn]] void usage_error(const std::string &msg)
{
    cli_usage_error(PROG, USAGE, "%s", msg.c_str());
}

/* A number of an option, or exit 2 with cli's message naming the option and the range. */
double number(const char *opt, const char *s, double lo, double hi)
{
    double v;
    if (cli_double(PROG, opt, s, lo, hi, &v) != 0)
        std::exit(2);
    return v;
}

long integer(const char *opt, const char *s, long lo, long hi)
{
    long v;
    if (cli_long(PROG, opt, s, lo, hi, &v) != 0)
        std::exit(2);
    return v;
}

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

const char *PRINT_HEADER = "seq,utime,robot_seen,x,y,theta,ball_seen,ball_x,ball_y\n";
const char *CSV_HEADER = "frame,utime,robot_x,robot_y,robot_theta,robot_seen,ball_x,ball_y,"
                         "ball_seen,front_area_px,back_area_px,ball_area_px\n";

void csv_result(FILE *f, int32_t seq, int64_t utime, const track_result_t &r)
{
    std::fprintf(f, "%d,%lld,%.5f,%.5f,%.5f,%d,%.5f,%.5f,%d,%.1f,%.1f,%.1f\n", seq,
                 (long long)utime, r.robot.x, r.robot.y, r.robot.theta, r.robot_seen, r.ball.x,
                 r.ball.y, r.ball_seen, r.front_area_px, r.back_area_px, r.ball_area_px);
}

/* Images of a folder, by name. */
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

/* Click mode: the user clicks n points in the order of names (the four field corners for
 * --click, the front patch, back patch and ball for --click-colours), told on the image which
 * comes next; Backspace takes the last click back, Esc cancels. The window has no toolbar (its
 * pixels are the frame's, so a click is a frame pixel). */
struct click_task_t {
    const char *opt;    /* "--click" */
    const char *alt;    /* the option that gives the same by numbers: "--corners" */
    const char *intro;  /* "the field's four corners" */
    const char *item;   /* "corner" */
    int n;
    const char *const *names;
};

const char *const CORNER_NAMES[4] = {
    "(-L/2,-W/2): far from the goal, right (looking at the goal)",
    "(+L/2,-W/2): goal line, right", "(+L/2,+W/2): goal line, left",
    "(-L/2,+W/2): far from the goal, left"};
const char *const COLOUR_NAMES[3] = {"the front patch", "the back patch", "the ball"};
const click_task_t CLICK_CORNERS = {"--click", "--corners", "the field's four corners",
                                    "corner", 4, CORNER_NAMES};
const click_task_t CLICK_COLOURS = {"--click-colours", "--colours-at",
                                    "the robot's two patches and the ball", "point", 3,
                                    COLOUR_NAMES};

bool click_points(const cv::Mat &frame, const click_task_t &t, double (*out)[2], std::string *why)
{
    const char *disp = std::getenv("DISPLAY"), *way = std::getenv("WAYLAND_DISPLAY");
    if ((!disp || !*disp) && (!way || !*way)) {
        *why = std::string(t.opt) + " needs a display (DISPLAY is not set); give " + t.intro +
               " with " + t.alt;
        return false;
    }
    const std::string window = std::string("drl-track ") + t.opt;
    struct st_t {
        std::vector<cv::Point2d> pts;
        size_t n;
    } st{{}, (size_t)t.n};
    std::fprintf(stderr, "drl-track: click %s in the window, in this order:\n", t.intro);
    for (int i = 0; i < t.n; i++)
        std::fprintf(stderr, "  %d. %s\n", i + 1, t.names[i]);
    std::fprintf(stderr, "  (Backspace: undo the last click; Esc: cancel)\n");
    try {
        cv::namedWindow(window, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
        cv::setMouseCallback(window, [](int ev, int x, int y, int, void *u) {
            auto *s = static_cast<st_t *>(u);
            if (ev == cv::EVENT_LBUTTONDOWN && s->pts.size() < s->n)
                s->pts.emplace_back(x, y);
        }, &st);
        while (st.pts.size() < st.n) {
            cv::Mat show = frame.channels() == 1 ? cv::Mat() : frame.clone();
            if (frame.channels() == 1)
                cv::cvtColor(frame, show, cv::COLOR_GRAY2BGR);
            for (size_t i = 0; i < st.pts.size(); i++) {
                cv::circle(show, st.pts[i], 4, cv::Scalar(0, 0, 255), 2);
                cv::putText(show, std::to_string(i + 1), st.pts[i] + cv::Point2d(6, -6),
                            cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 255), 1);
            }
            std::string line = std::string(t.item) + " " + std::to_string(st.pts.size() + 1) +
                               "/" + std::to_string(t.n) + " " + t.names[st.pts.size()];
            // outlined text, so that it reads on any field and hides little of it
            cv::putText(show, line, cv::Point(4, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                        cv::Scalar(0, 0, 0), 3);
            cv::putText(show, line, cv::Point(4, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                        cv::Scalar(255, 255, 255), 1);
            cv::imshow(window, show);
            int k = cv::waitKey(30);
            if (k == 27) {
                *why = std::string(t.opt) + ": cancelled";
                cv::destroyAllWindows();
                return false;
            }
            if ((k == 8 || k == 127) && !st.pts.empty())
                st.pts.pop_back();
        }
        cv::destroyAllWindows();
    } catch (const cv::Exception &e) {
        *why = std::string(t.opt) + ": cannot open a window: " + e.msg;
        return false;
    }
    for (int i = 0; i < t.n; i++) {
        out[i][0] = st.pts[(size_t)i].x;
        out[i][1] = st.pts[(size_t)i].y;
    }
    return true;
}

void print_result(int32_t seq, int64_t utime, const track_result_t &r)
{
    std::printf("%d,%lld,%d,%.5f,%.5f,%.5f,%d,%.5f,%.5f\n", seq, (long long)utime, r.robot_seen,
                r.robot.x, r.robot.y, r.robot.theta, r.ball_seen, r.ball.x, r.ball.y);
}

/* Opens a V4L2 device, video or image; false with a message saying why not. need_size: a
 * device must give the config's image size. */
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

/* A capture's next frame. A video whose compressed frames are JPEGs (MJPG, in AVI, MKV or
 * MOV, whatever its fourcc says) is read as those frames (CAP_PROP_FORMAT -1) and decoded by
 * track_jpeg_decode: the pixels drl.image_t JPEGs and drl-track-bench give, at less cost than
 * FFmpeg's decoder and colour conversion (whose chroma is not interpolated). Other videos and
 * devices give OpenCV's frames. next(): 1 a frame; 0 the end; -1 a frame that does not decode
 * (reason in *why). */
class frame_source_t {
public:
    void start(cv::VideoCapture *cap, const std::string &video)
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
    int next(cv::Mat *frame, std::string *why)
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

    /* The last frame's time in the video, us: OpenCV's position, which its FFmpeg reader only
     * keeps while it decodes; for compressed frames the frame index over the frame rate. */
    int64_t video_utime() const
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

private:
    cv::VideoCapture *cap_ = nullptr;
    bool raw_jpeg_ = false, pending_ = false;
    cv::Mat packet_;
};

/* The command as typed, for the config it writes: the program's own name without its folder,
 * arguments with spaces or quotes single-quoted. */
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

}  // namespace

int main(int argc, char **argv)
{
    io_init("drl-track");
    std::string config_path, calibrate_out, device, video, image, image_channel = DRL_CHANNEL_IMAGE;
    std::string track_channel = DRL_CHANNEL_TRACK, lcm_in, lcm_out, images_dir, intrinsics_path;
    std::string csv_path, check_config, png_out, out_path, intr_out;
    bool have_lcm_in = false, have_lcm_out = false, publish = true, print = false, quiet = false;
    bool click = false, sample = false, have_corners = false, click_colours = false;
    bool have_colours_at = false, tangential = false;
    double camera_height = 0, square = 0;
    double corners[4][2], colours_at[3][2];
    int board_cols = 0, board_rows = 0;
    long max_frames = -1;
    int threads = 1;
    enum {
        O_CONFIG = 256, O_CALIBRATE, O_CAMH, O_DEVICE, O_VIDEO, O_IMAGE, O_IMAGES, O_LCMIN,
        O_IMGCH, O_LCMOUT, O_TRKCH, O_NOPUB, O_PRINT, O_CSV, O_MAXF, O_THREADS, O_QUIET,
        O_INTR, O_CORNERS, O_CLICK, O_SAMPLE, O_OUT, O_CHECK, O_PNG, O_CALINTR, O_BOARD, O_SQUARE,
        O_COLAT, O_CLICKCOL, O_TANG
    };
    static const struct option opts[] = {
        {"help", no_argument, nullptr, 'h'},
        {"config", required_argument, nullptr, O_CONFIG},
        {"calibrate", required_argument, nullptr, O_CALIBRATE},
        {"camera-height", required_argument, nullptr, O_CAMH},
        {"tangential", no_argument, nullptr, O_TANG},
        {"device", required_argument, nullptr, O_DEVICE},
        {"video", required_argument, nullptr, O_VIDEO},
        {"image", required_argument, nullptr, O_IMAGE},
        {"images", required_argument, nullptr, O_IMAGES},
        {"lcm-in", required_argument, nullptr, O_LCMIN},
        {"image-channel", required_argument, nullptr, O_IMGCH},
        {"lcm-out", required_argument, nullptr, O_LCMOUT},
        {"track-channel", required_argument, nullptr, O_TRKCH},
        {"no-publish", no_argument, nullptr, O_NOPUB},
        {"print", no_argument, nullptr, O_PRINT},
        {"csv", required_argument, nullptr, O_CSV},
        {"max-frames", required_argument, nullptr, O_MAXF},
        {"threads", required_argument, nullptr, O_THREADS},
        {"quiet", no_argument, nullptr, O_QUIET},
        {"intrinsics", required_argument, nullptr, O_INTR},
        {"corners", required_argument, nullptr, O_CORNERS},
        {"click", no_argument, nullptr, O_CLICK},
        {"sample-colours", no_argument, nullptr, O_SAMPLE},
        {"sample-colors", no_argument, nullptr, O_SAMPLE},
        {"colours-at", required_argument, nullptr, O_COLAT},
        {"colors-at", required_argument, nullptr, O_COLAT},
        {"click-colours", no_argument, nullptr, O_CLICKCOL},
        {"click-colors", no_argument, nullptr, O_CLICKCOL},
        {"out", required_argument, nullptr, O_OUT},
        {"check", required_argument, nullptr, O_CHECK},
        {"png", required_argument, nullptr, O_PNG},
        {"calibrate-intrinsics", required_argument, nullptr, O_CALINTR},
        {"chessboard", required_argument, nullptr, O_BOARD},
        {"square", required_argument, nullptr, O_SQUARE},
        {nullptr, 0, nullptr, 0},
    };
    int o;
    while ((o = cli_getopt(PROG, USAGE, argc, argv, opts, nullptr)) != -1) {
        switch (o) {
        case O_CONFIG: config_path = optarg; break;
        case O_CALIBRATE: calibrate_out = optarg; break;
        case O_CAMH: camera_height = number("--camera-height", optarg, 0.2, 20); break;
        case O_TANG: tangential = true; break;
        case O_DEVICE: device = optarg; break;
        case O_VIDEO: video = optarg; break;
        case O_IMAGE: image = optarg; break;
        case O_IMAGES: images_dir = optarg; break;
        case O_LCMIN: lcm_in = optarg; have_lcm_in = true; break;
        case O_IMGCH: image_channel = optarg; break;
        case O_LCMOUT: lcm_out = optarg; have_lcm_out = true; break;
        case O_TRKCH: track_channel = optarg; break;
        case O_NOPUB: publish = false; break;
        case O_PRINT: print = true; break;
        case O_CSV: csv_path = optarg; break;
        case O_MAXF: max_frames = integer("--max-frames", optarg, 0, 1000000000000L); break;
        case O_THREADS: threads = (int)integer("--threads", optarg, 1, 64); break;
        case O_QUIET: quiet = true; break;
        case O_INTR: intrinsics_path = optarg; break;
        case O_CORNERS:
            /* u0,v0,u1,v1,u2,v2,u3,v3: corners[i] = (u_i, v_i). */
            if (cli_doubles(PROG, "--corners", optarg, 8, -1e5, 1e5, &corners[0][0]) != 0)
                return 2;
            have_corners = true;
            break;
        case O_CLICK: click = true; break;
        case O_SAMPLE: sample = true; break;
        case O_COLAT:
            /* fu,fv,bu,bv,au,av: colours_at[k] = (u_k, v_k), front, back, ball. */
            if (cli_doubles(PROG, "--colours-at", optarg, 6, 0, 1e5, &colours_at[0][0]) != 0)
                return 2;
            have_colours_at = sample = true;
            break;
        case O_CLICKCOL: click_colours = sample = true; break;
        case O_OUT: out_path = optarg; break;
        case O_CHECK: check_config = optarg; break;
        case O_PNG: png_out = optarg; break;
        case O_CALINTR: intr_out = optarg; break;
        case O_BOARD: {
            char x = 0, tail = 0;
            if (std::sscanf(optarg, "%d%c%d%c", &board_cols, &x, &board_rows, &tail) != 3 ||
                (x != 'x' && x != 'X') || board_cols < 3 || board_cols > 50 || board_rows < 3 ||
                board_rows > 50)
                usage_error(std::string("--chessboard: want COLSxROWS inner corners, 3..50 each "
                                        "(e.g. 9x6), got '") + optarg + "'");
            break;
        }
        case O_SQUARE: square = number("--square", optarg, 0.001, 1); break;
        }
    }
    /* --check CONFIG IMAGE: the image may come as the positional argument. */
    if (!check_config.empty() && image.empty() && optind < argc)
        image = argv[optind++];
    if (optind < argc)
        usage_error(std::string("unexpected argument '") + argv[optind] + "'");
    const int modes = !calibrate_out.empty() + !check_config.empty() + !intr_out.empty() +
                      (sample && calibrate_out.empty());
    if (modes > 1)
        usage_error("give one of --calibrate, --sample-colours (alone), --check, "
                    "--calibrate-intrinsics");
    if (have_corners && click)
        usage_error("--corners and --click both give the corners: choose one");
    if (have_colours_at && click_colours)
        usage_error("--colours-at and --click-colours both say where the patches and the ball "
                    "are: choose one");
    if ((have_corners || click || !intrinsics_path.empty() || camera_height > 0 || tangential) &&
        calibrate_out.empty())
        usage_error("--corners, --click, --intrinsics, --camera-height and --tangential go with "
                    "--calibrate");
    if (tangential && !intrinsics_path.empty())
        usage_error("--tangential is for self-calibration; with --intrinsics, p1 and p2 come "
                    "from the intrinsics file");
    if (!intr_out.empty() && (board_cols == 0 || !(square > 0)))
        usage_error("--calibrate-intrinsics needs --chessboard COLSxROWS and --square M");
    if (sample && calibrate_out.empty() && (out_path.empty() || config_path.empty()))
        usage_error("--sample-colours without --calibrate needs --config CAL.yml and --out OUT.yml");
    if (!check_config.empty()) {
        if (image.empty())
            usage_error("--check CONFIG.yml IMAGE: give the image (a still frame)");
        config_path = check_config;
    }
    int nsrc = !device.empty() + !video.empty() + !image.empty() + have_lcm_in + !images_dir.empty();
    if (nsrc != 1) {
        std::fprintf(stderr, "drl-track: give exactly one source: --device, --video, --image, "
                             "--images or --lcm-in (see --help)\n");
        return 2;
    }
    if (!images_dir.empty() && intr_out.empty())
        usage_error("--images (a folder) is for --calibrate-intrinsics");
    if (!intr_out.empty() && video.empty() && images_dir.empty())
        usage_error("--calibrate-intrinsics reads --video FILE or --images DIR");
    if (calibrate_out.empty() && config_path.empty() && intr_out.empty()) {
        std::fprintf(stderr, "drl-track: --config FILE.yml is required (make one with "
                             "--calibrate; config/track-sim.yml fits drl-camera)\n");
        return 2;
    }
    /* A missing output folder is created (and said); one that cannot be is a run-time error. */
    const std::pair<const char *, const std::string *> outputs[] = {
        {"--calibrate", &calibrate_out}, {"--csv", &csv_path}, {"--png", &png_out},
        {"--out", &out_path}, {"--calibrate-intrinsics", &intr_out}};
    for (const auto &out : outputs)
        if (!out.second->empty() && cli_output_file(PROG, out.first, out.second->c_str()) != 0)
            return 1;
    cv::setNumThreads(threads);

    if (!intr_out.empty()) {
        /* Intrinsics from chessboard frames: a folder of images or (up to 60 evenly spread)
         * frames of a video. */
        std::vector<cv::Mat> frames;
        std::string why;
        if (!images_dir.empty()) {
            std::vector<std::string> names;
            if (!list_images(images_dir, &names, &why))
                return die(why);
            for (const std::string &n : names) {
                cv::Mat m = cv::imread(n, cv::IMREAD_COLOR);
                if (m.empty())
                    return die(n + " is not an image this OpenCV can read");
                frames.push_back(m);
            }
        } else {
            cv::VideoCapture vc;
            struct stat st;
            if (stat(video.c_str(), &st) != 0)
                return die("no such file: " + video);
            if (!vc.open(video, cv::CAP_FFMPEG))
                return die(video + " is not a video (or not in a format this OpenCV can read)");
            std::vector<cv::Mat> all;
            cv::Mat f;
            while (vc.read(f) && !f.empty() && (max_frames < 0 || (long)all.size() < max_frames))
                all.push_back(f.clone());
            const size_t step = std::max<size_t>(1, all.size() / 60);
            for (size_t i = 0; i < all.size(); i += step)
                frames.push_back(all[i]);
        }
        track_camera_t k{};
        double rms = 0;
        int used = 0;
        if (track_calibrate_intrinsics(frames, board_cols, board_rows, square, &k, &rms, &used,
                                       &why) != TRACK_OK)
            return die("intrinsics calibration failed: " + why);
        if (track_intrinsics_save(intr_out.c_str(), k, frames[0].cols, frames[0].rows, rms,
                                  &why) != TRACK_OK)
            return die(why);
        std::printf("drl-track: chessboard found in %d of %zu frames; RMS reprojection error "
                    "%.3f px; fx %.2f fy %.2f cx %.2f cy %.2f; k1 %.5f k2 %.5f p1 %.5f p2 %.5f "
                    "k3 %.5f; wrote %s\n",
                    used, frames.size(), rms, k.fx, k.fy, k.cx, k.cy, k.dist[0], k.dist[1],
                    k.dist[2], k.dist[3], k.dist[4], intr_out.c_str());
        return 0;
    }

    track_config_t cfg = track_default_config();
    std::string why;
    if (!config_path.empty()) {
        int st = track_config_load(config_path.c_str(), &cfg, &why);
        if (st != TRACK_OK)
            return die("bad config: " + why);
    }
    /* --sample-colours on a frame: the search, or the pixels --colours-at or --click-colours
     * give. False with the reason in why. */
    auto sample_colours = [&](const cv::Mat &frame, std::string *rep) {
        if (click_colours && !click_points(frame, CLICK_COLOURS, colours_at, &why))
            return false;
        const bool given = have_colours_at || click_colours;
        return track_sample_colours_at(frame, &cfg, given ? colours_at : nullptr, rep, &why) ==
               TRACK_OK;
    };

    /* Frames from a capture (device, video, image) or from LCM. */
    cv::VideoCapture cap;
    cv::Mat still;
    lcm_t *lin = nullptr, *lout = nullptr;
    /* Calibration takes the size the camera gives; tracking needs the config's. */
    if (!device.empty() && !open_capture("device", device, cfg, calibrate_out.empty(), &cap, &why))
        return die(why);
    if (!video.empty() && !open_capture("video", video, cfg, false, &cap, &why))
        return die(why);
    frame_source_t source;
    if (cap.isOpened())
        source.start(&cap, video);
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
            if (source.next(&frame, &why) != 1)
                return die("the source gave no frame to calibrate on" +
                           (why.empty() ? std::string() : ": " + why));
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
        track_camera_t intr{};
        int iw = 0, ih = 0;
        if (!intrinsics_path.empty()) {
            if (track_intrinsics_load(intrinsics_path.c_str(), &intr, &iw, &ih, &why) != TRACK_OK)
                return die("bad intrinsics: " + why);
            if (iw != frame.cols || ih != frame.rows)
                return die("the intrinsics are for " + std::to_string(iw) + " x " +
                           std::to_string(ih) + " images, the frame is " +
                           std::to_string(frame.cols) + " x " + std::to_string(frame.rows));
        }
        if (click && !click_points(frame, CLICK_CORNERS, corners, &why))
            return die(why);
        track_calib_opts_t co = {intrinsics_path.empty() ? nullptr : &intr, camera_height,
                                 (have_corners || click) ? corners : nullptr, 0, nullptr, nullptr,
                                 tangential ? 1 : 0};
        track_calib_report_t rep{};
        int st = track_calibrate_field(frame, co, &cfg, &rep, &why);
        if (st != TRACK_OK)
            return die("calibration failed: " + why);
        std::string colours;
        if (sample && !sample_colours(frame, &colours))
            return die(why + " (nothing written)");
        st = track_config_save(calibrate_out.c_str(), &cfg, &why,
                               command_line(argc, argv).c_str());
        if (st != TRACK_OK)
            return die(why);
        char tang[64] = "";
        if (tangential)
            std::snprintf(tang, sizeof tang, ", p1 %.4f, p2 %.4f", rep.p1, rep.p2);
        std::fprintf(stderr,
                     "drl-track: wrote %s: %d border samples, field points off their lines by "
                     "%.2f mm RMS (max %.2f mm); corners (%.2f, %.2f) (%.2f, %.2f) (%.2f, %.2f) "
                     "(%.2f, %.2f) px; camera at (%.3f, %.3f, %.3f) m; f %.1f px, k1 %.4f, k2 "
                     "%.4f%s%s; goal end told by %s\n",
                     calibrate_out.c_str(), rep.samples, rep.rms_mm, rep.max_mm,
                     cfg.corners_px[0][0], cfg.corners_px[0][1], cfg.corners_px[1][0],
                     cfg.corners_px[1][1], cfg.corners_px[2][0], cfg.corners_px[2][1],
                     cfg.corners_px[3][0], cfg.corners_px[3][1], cfg.camera_xyz[0],
                     cfg.camera_xyz[1], cfg.camera_xyz[2], rep.focal_px, rep.k1, rep.k2,
                     tang,
                     intrinsics_path.empty() ? " (self-calibrated)" : " (from --intrinsics)",
                     rep.goal_cue ? rep.goal_cue : "?");
        if (rep.corner_at_edge)
            std::fprintf(stderr,
                         "drl-track: warning: a field corner is at the image's edge (see the "
                         "corners above): the border fitted well, but a camera that shows the "
                         "whole border with some carpet around it is safer\n");
        if (rep.patch_px > 0 && rep.patch_px < 60)
            std::fprintf(stderr,
                         "drl-track: warning: the field is small in this image: a patch of the "
                         "robot is %.0f px at the field's far corners (about 60 or more give "
                         "sub-millimetre poses); a camera nearer the field or a longer lens "
                         "helps\n",
                         rep.patch_px);
        if (rep.rms_mm > 0.5)
            std::fprintf(stderr,
                         "drl-track: warning: the border fits poorly (%.2f mm RMS, max %.2f mm; "
                         "0.1-0.3 mm is usual): look at drl-track --check %s with this frame "
                         "for what lies on the lines (an object, a bent or hidden border)\n",
                         rep.rms_mm, rep.max_mm, calibrate_out.c_str());
        if (intrinsics_path.empty() && camera_height <= 0) {
            /* Whether this frame fixes the height: 1.5 % of it is about 1 mm at the field's
             * corners for the robot's marker 75 mm up. */
            const double sd = rep.height_sd_m, hz = cfg.camera_xyz[2];
            if (sd < 0.015 * hz)
                std::fprintf(stderr,
                             "drl-track: the camera's tilt (%.1f deg) fixes its focal length: "
                             "height %.3f m, to +-%.3f m from this frame\n",
                             rep.tilt_deg, hz, sd);
            else
                std::fprintf(stderr,
                             "drl-track: note: this frame fixes the camera's height only to "
                             "about +-%.2f m (found %.3f m, f %.1f px): a camera %.1f deg from "
                             "straight down trades height against focal length, and the robot's "
                             "marker 75 mm up is placed through that height (on a lab-like "
                             "camera at 1.6 m a height 10 %% off put the robot 3.8 mm off at "
                             "p95). Measure the height once with a tape and calibrate with "
                             "--camera-height H (to +-5 cm: 0.6-1.1 mm), give --intrinsics from "
                             "a chessboard, or tilt the camera by 7 degrees or more\n",
                             std::min(sd, 9.99), hz, rep.focal_px, rep.tilt_deg);
        }
        if (sample)
            std::fprintf(stderr, "drl-track: colours: %s\n", colours.c_str());
        if (lin)
            lcm_destroy(lin);
        return 0;
    }

    if (!check_config.empty()) {
        if (!cfg.has_camera)
            return die(check_config + " has no camera model (an older corners-only config): "
                       "calibrate again with --calibrate");
        std::vector<cv::Point2f> samples;
        std::vector<double> res;
        track_calib_opts_t co = {&cfg.camera, 0, cfg.corners_px, 1, &samples, &res, 0};
        track_calib_report_t rep{};
        track_config_t tmp = cfg;
        int st = track_calibrate_field(still, co, &tmp, &rep, &why);
        if (st != TRACK_OK)
            std::fprintf(stderr, "drl-track: no border samples measured: %s\n", why.c_str());
        track_tracker_t tracker(cfg);
        track_result_t r;
        if (tracker.process(still, &r) != TRACK_OK)
            return die("the image is " + std::to_string(still.cols) + " x " +
                       std::to_string(still.rows) + ", the config wants " +
                       std::to_string(cfg.width) + " x " + std::to_string(cfg.height));
        cv::Mat pic;
        track_draw_check(still, cfg, samples, res, r, &pic);
        if (png_out.empty()) {
            size_t dot = image.rfind('.');
            png_out = (dot == std::string::npos || dot < image.rfind('/') + 1 ? image
                                                                                : image.substr(0, dot)) +
                      "_check.png";
        }
        std::vector<uint8_t> png;
        if (!cv::imencode(".png", pic, png) || io_write_file(png_out.c_str(), png.data(), png.size()))
            return die("cannot write " + png_out + ": " + std::strerror(errno));
        std::printf("check: %d field points (border and centre line samples) off their lines by "
                    "%.2f mm RMS, max %.2f mm; robot %s; ball %s; wrote %s\n",
                    rep.samples, rep.rms_mm, rep.max_mm,
                    r.robot_seen ? "seen" : "not seen", r.ball_seen ? "seen" : "not seen",
                    png_out.c_str());
        if (r.robot_seen)
            std::printf("robot: x %.4f y %.4f theta %.4f (patch areas %.0f, %.0f px, distance "
                        "%.1f mm)\n",
                        r.robot.x, r.robot.y, r.robot.theta, r.front_area_px, r.back_area_px,
                        1000 * r.patch_distance_m);
        if (r.ball_seen)
            std::printf("ball: x %.4f y %.4f (area %.0f px)\n", r.ball.x, r.ball.y, r.ball_area_px);
        return st == TRACK_OK ? 0 : 1;
    }
    if (sample) {
        cv::Mat frame = still;
        if (frame.empty() && cap.isOpened() && source.next(&frame, &why) != 1)
            return die("the source gave no frame to sample colours from" +
                       (why.empty() ? std::string() : ": " + why));
        if (frame.empty())
            return die("--sample-colours reads a --image, --video or --device frame");
        std::string rep;
        if (!sample_colours(frame, &rep))
            return die(why + " (nothing written)");
        if (track_config_save(out_path.c_str(), &cfg, &why) != TRACK_OK)
            return die(why);
        std::fprintf(stderr, "drl-track: colours: %s; wrote %s\n", rep.c_str(), out_path.c_str());
        return 0;
    }

    FILE *csv = nullptr;
    if (!csv_path.empty()) {
        csv = std::fopen(csv_path.c_str(), "w");
        if (!csv)
            return die("cannot write " + csv_path + ": " + std::strerror(errno));
        std::fputs(CSV_HEADER, csv);
    }
    if (print)
        std::fputs(PRINT_HEADER, stdout);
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
    const double t0 = io_now();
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
            FILE *csv;
        } ctx = {&runner, print, csv};
        auto h = [](const lcm_recv_buf_t *rb, const char *, void *u) {
            ctx_t *c = static_cast<ctx_t *>(u);
            track_result_t r;
            drl_image_t m;
            std::string e;
            int st = c->runner->on_image_bytes(rb->data, rb->data_size, &r);
            if (st == TRACK_OK && (c->print || c->csv) &&
                track_image_view(rb->data, rb->data_size, &m, &e) == TRACK_OK) {
                if (c->print)
                    print_result(m.seq, m.utime, r);
                if (c->csv)
                    csv_result(c->csv, m.seq, m.utime, r);
            }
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
                const int got = source.next(&frame, &why);
                if (got == 0) {
                    if (seq == 0)
                        return die("the source gave no frames");
                    break;
                }
                if (got < 0) {
                    runner.on_malformed(seq, why);
                    report_malformed();
                    seq++;
                    continue;
                }
                utime = !video.empty() ? source.video_utime() : now_us();
            }
            if (runner.on_frame(frame, utime, seq, &res) == TRACK_OK) {
                if (print)
                    print_result(seq, utime, res);
                if (csv)
                    csv_result(csv, seq, utime, res);
            }
            report_malformed();
            seq++;
        }
    }
    double secs = io_now() - t0;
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
    if (csv && io_close(csv) != 0)
        return die("writing " + csv_path + " failed: " + std::strerror(errno));
    if (lout && lout != lin)
        lcm_destroy(lout);
    if (lin)
        lcm_destroy(lin);
    if (c.processed == 0 && c.malformed > 0)
        return die("no frame could be used: " + runner.last_error());
    return 0;
}
