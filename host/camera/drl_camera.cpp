/* drl-camera: renders a scripted scene with the synthetic overhead camera and writes it to a
 * video file, PNG snapshots, and/or publishes it as drl.image_t on LCM. See --help. */
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <getopt.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lcm/lcm.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "cli/io.h"
#include "cli/cli.h"
#include "drl_channels.h"
#include "drl_image_t.h"
#include "sim/camera.h"

namespace {

const char *USAGE =
    "usage: drl-camera [options]\n"
    "Renders frames of the ball-pushing field from the synthetic overhead camera (640 x 480 BGR).\n"
    "Outputs (at least one):\n"
    "  --out FILE.avi         write a video (MJPG; --codec ffv1 for lossless, use .mkv or .avi)\n"
    "  --codec NAME           mjpg (default) or ffv1\n"
    "  --lcm URL              publish drl.image_t on LCM (e.g. udpm://239.255.76.67:7667?ttl=0,\n"
    "                         file:///tmp/cam.lcmlog?mode=w); \"\" means LCM's default URL\n"
    "  --png FILE.png         write the first frame as PNG (e.g. for drl-track --calibrate)\n"
    "  --truth FILE.csv       write the true scene of every frame (field frame, m and rad)\n"
    "  --intrinsics-out FILE.yml  write the camera's true intrinsics (OpenCV calibration YAML:\n"
    "                         camera_matrix, distortion_coefficients, image size), as a\n"
    "                         chessboard calibration would give them, for drl-track --intrinsics\n"
    "Scene:\n"
    "  --script NAME          drive (default): the robot drives an arc to the ball and pushes it\n"
    "                         towards the goal; random: a random robot pose and ball per frame;\n"
    "                         empty: the field alone; still: robot and ball standing (for\n"
    "                         drl-track --sample-colours)\n"
    "  --frames N             number of frames, 1..1000000 (default 300)\n"
    "  --fps F                frame rate, 0.1..1000, for utime and the video (default 30)\n"
    "  --seed S               seed of the noise and of the random script, 0..2^53 (default 1)\n"
    "Camera (defaults from camera_default_config()):\n"
    "  --noise SIGMA          pixel noise, grey levels 0..50 (default 3)\n"
    "  --blur SIGMA           optical blur, px 0..10 (default 0.7)\n"
    "  --tilt DEG             tilt from straight down, -59..59 (default 2)\n"
    "  --yaw DEG              image rotation, -360..360 (default 1)\n"
    "  --height M             camera height, 0.2..20 m (default 2)\n"
    "  --focal PX             focal length, 50..20000 px (default 700)\n"
    "  --principal U,V        principal point (and centre of distortion), px, 0..image size\n"
    "                         (default: the image centre, ((w - 1) / 2, (h - 1) / 2))\n"
    "  --gradient G           lighting gradient across the image, 0..2 (default 0.3)\n"
    "  --vignette V           gain loss at the corners, 0..0.9 (default 0.1)\n"
    "  --k1 K --k2 K --k3 K   radial distortion, -0.9..0.9 each (default 0: pinhole)\n"
    "  --p1 P --p2 P          tangential distortion, -0.09..0.09 each (default 0)\n"
    "  --shadow S             soft shadow: gain loss 0..0.9 at its core (default 0: none)\n"
    "  --shadow-at U,V        shadow centre as fractions of width, height (default 0.3,0.4)\n"
    "  --shadow-radius PX     core radius, 0..5000 px (default 80)\n"
    "  --shadow-soft PX       soft edge (Gaussian sigma), 0..5000 px (default 40)\n"
    "  --exposure S           motion blur over an exposure of S seconds, 0..0.5 (default 0)\n"
    "  --mjpg-quality Q       JPEG-compress every frame (4:2:0 chroma) at quality 1..100, as an\n"
    "                         MJPG webcam does (default 0: off)\n"
    "  --supersample K        draw the robot and the ball K times finer without anti-aliasing\n"
    "                         and average over each pixel, as a sensor does, 1..8 (default 1:\n"
    "                         OpenCV's anti-aliased polygons)\n"
    "  --front-bgr B,G,R      front patch colour (default 200,40,230: magenta)\n"
    "  --back-bgr B,G,R       back patch colour (default 220,90,20: blue)\n"
    "  --ball-bgr B,G,R       ball colour (default 20,110,250: orange)\n"
    "  --goal-style S         lined (default): a grey goal box edged by white lines; plain: the\n"
    "                         box without lines; open: lined, and no border line across its mouth;\n"
    "                         bars: light-grey posts and crossbar over a net floor, no box lines\n"
    "Field styles:\n"
    "  --line-width M         white lines' width, 0.002..0.1 m (default 0.02)\n"
    "  --no-centre-marks      leave out the centre line and circle\n"
    "  --carpet-margin M      carpet beyond the field's edge, 0..2 m (default 0.1)\n"
    "  --floor-bgr B,G,R      the floor beyond the carpet (default 70,72,78)\n"
    "  --carpet-bgr B,G,R     the carpet (default 40,130,30)\n"
    "  --carpet-texture A     carpet pile of +-A grey levels, 0..60 (default 0: flat)\n"
    "  --hot-spot G           a lamp's reflection adding gain G at its centre, 0..2 (default 0)\n"
    "  --hot-spot-at U,V      its centre as fractions of width, height (default 0.6,0.35)\n"
    "  --hot-spot-radius PX   its Gaussian sigma, 1..5000 px (default 60)\n"
    "  --pole-shadow S        a pole's thin shadow, gain loss 0..0.9 (default 0: none)\n"
    "  --pole-at U,V          a point on it as fractions of width, height (default 0.15,0.2)\n"
    "  --pole-dir DEG         its direction in the image, -360..360 (default 35)\n"
    "  --pole-width PX        its width, 0.5..500 px (default 6)\n"
    "  --round-patches        round colour patches (discs as wide as a patch is long)\n"
    "LCM:\n"
    "  --channel NAME         channel (default " DRL_CHANNEL_IMAGE ")\n"
    "  --jpeg Q               publish JPEG of quality 1..100 instead of raw BGR\n"
    "  --realtime             publish at --fps instead of as fast as possible\n"
    "  -h, --help             this text\n"
    "Exit status: 0 ok, 1 run-time error (output cannot be written), 2 usage error.\n";

const char *PROG = "drl-camera";

/* "B,G,R" of 0..255 each; exits 2 on a bad value. */
void parse_bgr(const char *opt, const char *s, uint8_t out[3])
{
    double v[3];
    if (cli_doubles(PROG, opt, s, 3, 0, 255, v) != 0)
        std::exit(2);
    for (int i = 0; i < 3; i++)
        out[i] = (uint8_t)std::lround(v[i]);
}

/* The camera's exact intrinsics as OpenCV's calibration YAML (what drl-track --intrinsics
 * reads). Returns 0, or -1 after saying why. */
int write_intrinsics(const camera_t *cam, const camera_config_t &cfg, const std::string &path)
{
    double K[4], dist[5], R[9], t[3];
    camera_model(cam, K, dist, R, t);
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "image_width" << cfg.width << "image_height" << cfg.height;
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(K[0], 0, K[2], 0, K[1], K[3], 0, 0, 1));
    fs << "distortion_coefficients" << cv::Mat(1, 5, CV_64F, dist).clone();
    const std::string text = fs.releaseAndGetString();
    if (io_write_file(path.c_str(), text.data(), text.size())) {
        std::fprintf(stderr, "drl-camera: writing --intrinsics-out %s failed: %s\n", path.c_str(),
                     std::strerror(errno));
        return -1;
    }
    return 0;
}

/* The "drive" script: the robot follows a curve (quadratic Bezier) to just behind the ball,
 * heading along the curve, then pushes the ball towards the goal. */
void script_drive(int i, int n, camera_scene_t *s)
{
    const double bx0 = 0.45, contact = 0.0375 + 0.02135;
    const double p0[2] = {-0.4, 0.3}, p1[2] = {0.0, -0.3}, p2[2] = {bx0 - contact, 0.0};
    double t = (double)i / (n > 1 ? n - 1 : 1);
    s->robot_present = 1;
    s->ball_present = 1;
    if (t < 0.7) {
        double u = t / 0.7, w = 1 - u;
        s->robot.x = w * w * p0[0] + 2 * w * u * p1[0] + u * u * p2[0];
        s->robot.y = w * w * p0[1] + 2 * w * u * p1[1] + u * u * p2[1];
        double dx = 2 * w * (p1[0] - p0[0]) + 2 * u * (p2[0] - p1[0]);
        double dy = 2 * w * (p1[1] - p0[1]) + 2 * u * (p2[1] - p1[1]);
        s->robot.theta = std::atan2(dy, dx);
        s->ball.x = bx0;
    } else {
        s->ball.x = bx0 + 0.3 * (t - 0.7) / 0.3;
        s->robot.x = s->ball.x - contact;
        s->robot.y = 0.0;
        s->robot.theta = 0.0;
    }
    s->ball.y = 0.0;
}

/* Velocities of the drive script by central differences (for motion blur). */
void script_drive_vel(int i, int n, double fps, camera_scene_t *s)
{
    camera_scene_t a, b;
    std::memset(&a, 0, sizeof a);
    std::memset(&b, 0, sizeof b);
    /* The script is continuous in i: evaluate it a tenth of a frame either side. */
    auto at = [&](double fi, camera_scene_t *o) {
        int i0 = (int)std::floor(fi);
        camera_scene_t p, q;
        std::memset(&p, 0, sizeof p);
        std::memset(&q, 0, sizeof q);
        script_drive(i0, n, &p);
        script_drive(i0 + 1, n, &q);
        double w = fi - i0;
        *o = p;
        o->robot.x = (1 - w) * p.robot.x + w * q.robot.x;
        o->robot.y = (1 - w) * p.robot.y + w * q.robot.y;
        o->robot.theta = p.robot.theta + w * std::remainder(q.robot.theta - p.robot.theta, 2 * M_PI);
        o->ball.x = (1 - w) * p.ball.x + w * q.ball.x;
        o->ball.y = (1 - w) * p.ball.y + w * q.ball.y;
    };
    at(i - 0.5, &a);
    at(i + 0.5, &b);
    s->robot_vel[0] = (b.robot.x - a.robot.x) * fps;
    s->robot_vel[1] = (b.robot.y - a.robot.y) * fps;
    s->robot_vel[2] = std::remainder(b.robot.theta - a.robot.theta, 2 * M_PI) * fps;
    s->ball_vel[0] = (b.ball.x - a.ball.x) * fps;
    s->ball_vel[1] = (b.ball.y - a.ball.y) * fps;
}

void script_still(camera_scene_t *s)
{
    s->robot_present = 1;
    s->ball_present = 1;
    s->robot = field_pose_t{-0.3, 0.1, 0.4};
    s->ball = field_point_t{0.25, -0.2};
}

void script_random(cv::RNG &rng, camera_scene_t *s)
{
    s->robot_present = 1;
    s->ball_present = 1;
    s->robot.x = rng.uniform(-0.68, 0.68);
    s->robot.y = rng.uniform(-0.43, 0.43);
    s->robot.theta = rng.uniform(-M_PI, M_PI);
    do {
        s->ball.x = rng.uniform(-0.7, 0.7);
        s->ball.y = rng.uniform(-0.45, 0.45);
    } while (std::hypot(s->ball.x - s->robot.x, s->ball.y - s->robot.y) < 0.12);
}

}  // namespace

/* A temporary name beside the video, keeping its extension (which picks the container):
 * "DIR/.NAME.XXXXXX.EXT", created empty; "" if it cannot be made. */
static std::string video_temp_name(const std::string &path)
{
    const size_t slash = path.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
    const size_t dot = base.rfind('.');
    const std::string ext = dot == std::string::npos ? "" : base.substr(dot);
    std::string t = dir + "." + base + ".XXXXXX" + ext;
    std::vector<char> buf(t.begin(), t.end());
    buf.push_back('\0');
    const int fd = mkstemps(buf.data(), (int)ext.size());
    if (fd < 0)
        return "";
    const mode_t mask = umask(0); /* mkstemps makes it 0600; a video is an ordinary file */
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    close(fd);
    return std::string(buf.data());
}

/* OpenCV's writer reports no write error (a full disk, `ulimit -f`): the video is read back
 * and must hold every frame before it is renamed over `path`; otherwise it is removed and
 * the error named. */
static int finish_video(cv::VideoWriter &writer, const std::string &tmp, const std::string &path,
                        int frames)
{
    writer.release();
    int n = 0;
    {
        cv::VideoCapture cap(tmp, cv::CAP_FFMPEG);
        cv::Mat f;
        while (cap.isOpened() && n <= frames && cap.read(f))
            n++;
    }
    if (n == frames && std::rename(tmp.c_str(), path.c_str()) == 0)
        return 0;
    const int e = errno;
    std::remove(tmp.c_str());
    if (n != frames)
        std::fprintf(stderr,
                     "drl-camera: writing --out %s failed: %d of %d frames could be read back "
                     "(a full disk or a file-size limit?)\n",
                     path.c_str(), n, frames);
    else
        std::fprintf(stderr, "drl-camera: --out %s: %s\n", path.c_str(), std::strerror(e));
    return -1;
}

int main(int argc, char **argv)
{
    io_init("drl-camera");
    camera_config_t cfg = camera_default_config();
    std::string out_video, lcm_url, png, truth, script = "drive", channel = DRL_CHANNEL_IMAGE;
    std::string codec = "mjpg", intrinsics_out;
    bool use_lcm = false, realtime = false;
    int frames = 300, jpeg_q = 0;
    double fps = 30.0;
    enum {
        O_OUT = 256, O_CODEC, O_LCM, O_PNG, O_TRUTH, O_SCRIPT, O_FRAMES, O_FPS, O_SEED, O_NOISE,
        O_BLUR, O_TILT, O_YAW, O_HEIGHT, O_FOCAL, O_GRADIENT, O_VIGNETTE, O_K1, O_K2, O_K3, O_P1,
        O_P2, O_SHADOW, O_SHADOW_AT, O_SHADOW_R, O_SHADOW_SOFT, O_EXPOSURE, O_MJPG, O_SUPERSAMPLE, O_FRONT,
        O_BACK, O_BALL, O_GOAL_STYLE, O_CHANNEL, O_JPEG, O_REALTIME, O_LINE_WIDTH,
        O_NO_CENTRE, O_MARGIN, O_FLOOR, O_CARPET, O_TEXTURE, O_HOT, O_HOT_AT, O_HOT_R, O_POLE,
        O_POLE_AT, O_POLE_DIR, O_POLE_W, O_ROUND, O_PRINCIPAL, O_INTRINSICS_OUT
    };
    static const struct option opts[] = {
        {"help", no_argument, nullptr, 'h'},
        {"out", required_argument, nullptr, O_OUT},
        {"codec", required_argument, nullptr, O_CODEC},
        {"lcm", required_argument, nullptr, O_LCM},
        {"png", required_argument, nullptr, O_PNG},
        {"truth", required_argument, nullptr, O_TRUTH},
        {"script", required_argument, nullptr, O_SCRIPT},
        {"frames", required_argument, nullptr, O_FRAMES},
        {"fps", required_argument, nullptr, O_FPS},
        {"seed", required_argument, nullptr, O_SEED},
        {"noise", required_argument, nullptr, O_NOISE},
        {"blur", required_argument, nullptr, O_BLUR},
        {"tilt", required_argument, nullptr, O_TILT},
        {"yaw", required_argument, nullptr, O_YAW},
        {"height", required_argument, nullptr, O_HEIGHT},
        {"focal", required_argument, nullptr, O_FOCAL},
        {"principal", required_argument, nullptr, O_PRINCIPAL},
        {"intrinsics-out", required_argument, nullptr, O_INTRINSICS_OUT},
        {"gradient", required_argument, nullptr, O_GRADIENT},
        {"vignette", required_argument, nullptr, O_VIGNETTE},
        {"k1", required_argument, nullptr, O_K1},
        {"k2", required_argument, nullptr, O_K2},
        {"k3", required_argument, nullptr, O_K3},
        {"p1", required_argument, nullptr, O_P1},
        {"p2", required_argument, nullptr, O_P2},
        {"shadow", required_argument, nullptr, O_SHADOW},
        {"shadow-at", required_argument, nullptr, O_SHADOW_AT},
        {"shadow-radius", required_argument, nullptr, O_SHADOW_R},
        {"shadow-soft", required_argument, nullptr, O_SHADOW_SOFT},
        {"exposure", required_argument, nullptr, O_EXPOSURE},
        {"mjpg-quality", required_argument, nullptr, O_MJPG},
        {"supersample", required_argument, nullptr, O_SUPERSAMPLE},
        {"front-bgr", required_argument, nullptr, O_FRONT},
        {"back-bgr", required_argument, nullptr, O_BACK},
        {"ball-bgr", required_argument, nullptr, O_BALL},
        {"goal-style", required_argument, nullptr, O_GOAL_STYLE},
        {"channel", required_argument, nullptr, O_CHANNEL},
        {"jpeg", required_argument, nullptr, O_JPEG},
        {"realtime", no_argument, nullptr, O_REALTIME},
        {"line-width", required_argument, nullptr, O_LINE_WIDTH},
        {"no-centre-marks", no_argument, nullptr, O_NO_CENTRE},
        {"carpet-margin", required_argument, nullptr, O_MARGIN},
        {"floor-bgr", required_argument, nullptr, O_FLOOR},
        {"carpet-bgr", required_argument, nullptr, O_CARPET},
        {"carpet-texture", required_argument, nullptr, O_TEXTURE},
        {"hot-spot", required_argument, nullptr, O_HOT},
        {"hot-spot-at", required_argument, nullptr, O_HOT_AT},
        {"hot-spot-radius", required_argument, nullptr, O_HOT_R},
        {"pole-shadow", required_argument, nullptr, O_POLE},
        {"pole-at", required_argument, nullptr, O_POLE_AT},
        {"pole-dir", required_argument, nullptr, O_POLE_DIR},
        {"pole-width", required_argument, nullptr, O_POLE_W},
        {"round-patches", no_argument, nullptr, O_ROUND},
        {nullptr, 0, nullptr, 0},
    };
    int o, idx = 0;
    while ((o = cli_getopt(PROG, USAGE, argc, argv, opts, &idx)) != -1) {
        const std::string opt = std::string("--") + opts[idx].name;
        const char *name = opt.c_str();
        auto num = [&](double lo, double hi) {
            double v;
            if (cli_double(PROG, name, optarg, lo, hi, &v) != 0)
                std::exit(2);
            return v;
        };
        auto integer = [&](long lo, long hi) {
            long v;
            if (cli_long(PROG, name, optarg, lo, hi, &v) != 0)
                std::exit(2);
            return v;
        };
        switch (o) {
        case O_OUT: out_video = optarg; break;
        case O_CODEC: codec = optarg; break;
        case O_LCM: lcm_url = optarg; use_lcm = true; break;
        case O_PNG: png = optarg; break;
        case O_TRUTH: truth = optarg; break;
        case O_SCRIPT: script = optarg; break;
        case O_FRAMES: frames = (int)integer(1, 1000000); break;
        case O_FPS: fps = num(0.1, 1000); break;
        case O_SEED: cfg.seed = (uint64_t)integer(0, 1L << 53); break;
        case O_NOISE: cfg.noise_sigma = num(0, 50); break;
        case O_BLUR: cfg.blur_sigma_px = num(0, 10); break;
        case O_TILT: cfg.tilt_deg = num(-59, 59); break;
        case O_YAW: cfg.yaw_deg = num(-360, 360); break;
        case O_HEIGHT: cfg.pos_z = num(0.2, 20); break;
        case O_FOCAL: cfg.focal_px = num(50, 20000); break;
        case O_PRINCIPAL: {
            double uv[2];
            if (cli_doubles(PROG, name, optarg, 2, 0, 8192, uv) != 0)
                return 2;
            cfg.cx_px = uv[0];
            cfg.cy_px = uv[1];
            break;
        }
        case O_INTRINSICS_OUT: intrinsics_out = optarg; break;
        case O_GRADIENT: cfg.light_gradient = num(0, 2); break;
        case O_VIGNETTE: cfg.vignette = num(0, 0.9); break;
        case O_K1: cfg.k1 = num(-0.9, 0.9); break;
        case O_K2: cfg.k2 = num(-0.9, 0.9); break;
        case O_K3: cfg.k3 = num(-0.9, 0.9); break;
        case O_P1: cfg.p1 = num(-0.09, 0.09); break;
        case O_P2: cfg.p2 = num(-0.09, 0.09); break;
        case O_SHADOW: cfg.shadow = num(0, 0.9); break;
        case O_SHADOW_AT: {
            double uv[2];
            if (cli_doubles(PROG, name, optarg, 2, -10, 10, uv) != 0)
                return 2;
            cfg.shadow_u = uv[0];
            cfg.shadow_v = uv[1];
            break;
        }
        case O_SHADOW_R: cfg.shadow_radius_px = num(0, 5000); break;
        case O_SHADOW_SOFT: cfg.shadow_soft_px = num(0, 5000); break;
        case O_EXPOSURE: cfg.exposure_s = num(0, 0.5); break;
        case O_MJPG: cfg.jpeg_quality = (int)integer(1, 100); break;
        case O_SUPERSAMPLE: cfg.supersample = (int)integer(1, 8); break;
        case O_FRONT: parse_bgr(name, optarg, cfg.front_bgr); break;
        case O_BACK: parse_bgr(name, optarg, cfg.back_bgr); break;
        case O_BALL: parse_bgr(name, optarg, cfg.ball_bgr); break;
        case O_GOAL_STYLE: {
            static const char *const STYLES[] = {"lined", "plain", "open", "bars", nullptr};
            const int k = cli_choice(PROG, name, optarg, STYLES);
            if (k < 0)
                return 2;
            cfg.goal_style = k; /* CAMERA_GOAL_LINED, _PLAIN, _OPEN, _BARS in that order */
            break;
        }
        case O_LINE_WIDTH: cfg.line_width_m = num(0.002, 0.1); break;
        case O_NO_CENTRE: cfg.centre_marks = 0; break;
        case O_MARGIN: cfg.carpet_margin_m = num(0, 2); break;
        case O_FLOOR: parse_bgr(name, optarg, cfg.floor_bgr); break;
        case O_CARPET: parse_bgr(name, optarg, cfg.carpet_bgr); break;
        case O_TEXTURE: cfg.carpet_texture = num(0, 60); break;
        case O_HOT: cfg.hot_spot = num(0, 2); break;
        case O_HOT_R: cfg.hot_spot_radius_px = num(1, 5000); break;
        case O_POLE: cfg.pole_shadow = num(0, 0.9); break;
        case O_POLE_DIR: cfg.pole_dir_deg = num(-360, 360); break;
        case O_POLE_W: cfg.pole_width_px = num(0.5, 500); break;
        case O_ROUND: cfg.round_patches = 1; break;
        case O_HOT_AT:
        case O_POLE_AT: {
            double uv[2];
            if (cli_doubles(PROG, name, optarg, 2, -10, 10, uv) != 0)
                return 2;
            (o == O_HOT_AT ? cfg.hot_spot_u : cfg.pole_u) = uv[0];
            (o == O_HOT_AT ? cfg.hot_spot_v : cfg.pole_v) = uv[1];
            break;
        }
        case O_CHANNEL: channel = optarg; break;
        case O_JPEG: jpeg_q = (int)integer(1, 100); break;
        case O_REALTIME: realtime = true; break;
        }
    }
    if (optind < argc)
        cli_usage_error(PROG, USAGE, "unexpected argument '%s'", argv[optind]);
    if (out_video.empty() && !use_lcm && png.empty() && truth.empty() && intrinsics_out.empty()) {
        std::fprintf(stderr, "drl-camera: no output: give --out, --lcm, --png, --truth or "
                             "--intrinsics-out\n");
        return 2;
    }
    {
        /* Two outputs in one file: the later would replace the earlier without a word. */
        const std::string *outs[] = {&out_video, &png, &truth, &intrinsics_out};
        const char *names[] = {"--out", "--png", "--truth", "--intrinsics-out"};
        auto same_path = [](const std::string &x, const std::string &y) {
            std::error_code e1, e2; /* also for files not made yet: x.png and ./x.png */
            namespace fs = std::filesystem;
            auto cx = fs::weakly_canonical(fs::absolute(x), e1);
            auto cy = fs::weakly_canonical(fs::absolute(y), e2);
            return x == y || io_same_file(x.c_str(), y.c_str()) || (!e1 && !e2 && cx == cy);
        };
        for (int a = 0; a < 4; a++)
            for (int b = a + 1; b < 4; b++)
                if (!outs[a]->empty() && !outs[b]->empty() && same_path(*outs[a], *outs[b])) {
                    std::fprintf(stderr, "drl-camera: %s and %s are the same file %s: give each "
                                 "output its own\n", names[a], names[b], outs[b]->c_str());
                    return 2;
                }
    }
    static const char *const CODECS[] = {"mjpg", "ffv1", nullptr};
    static const char *const SCRIPTS[] = {"drive", "random", "empty", "still", nullptr};
    if (cli_choice(PROG, "--codec", codec.c_str(), CODECS) < 0 ||
        cli_choice(PROG, "--script", script.c_str(), SCRIPTS) < 0)
        return 2;
    camera_t *cam;
    if (camera_create(&cfg, &cam) != CAMERA_OK) {
        std::fprintf(stderr, "drl-camera: bad camera settings (a lens that folds over, or a "
                             "camera below the robot's top)\n");
        return 2;
    }
    /* A missing output folder is created (and said); one that cannot be is a run-time error. */
    if ((!out_video.empty() && cli_output_file(PROG, "--out", out_video.c_str()) != 0) ||
        (!png.empty() && cli_output_file(PROG, "--png", png.c_str()) != 0) ||
        (!truth.empty() && cli_output_file(PROG, "--truth", truth.c_str()) != 0) ||
        (!intrinsics_out.empty() &&
         cli_output_file(PROG, "--intrinsics-out", intrinsics_out.c_str()) != 0)) {
        camera_destroy(cam);
        return 1;
    }
    if (!intrinsics_out.empty() && write_intrinsics(cam, cfg, intrinsics_out) != 0) {
        camera_destroy(cam);
        return 1;
    }
    cv::Mat img(cfg.height, cfg.width, CV_8UC3);
    cv::VideoWriter writer;
    std::string tmp_video;
    if (!out_video.empty()) {
        if (io_is_dir(out_video.c_str())) {
            std::fprintf(stderr, "drl-camera: --out %s is a folder; wants a video file name\n",
                         out_video.c_str());
            camera_destroy(cam);
            return 1;
        }
        tmp_video = video_temp_name(out_video);
        int fourcc = codec == "ffv1" ? cv::VideoWriter::fourcc('F', 'F', 'V', '1')
                                     : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
        if (tmp_video.empty() ||
            !writer.open(tmp_video, cv::CAP_FFMPEG, fourcc, fps, img.size(), true)) {
            std::fprintf(stderr, "drl-camera: cannot write video '%s' (codec %s)\n",
                         out_video.c_str(), codec.c_str());
            if (!tmp_video.empty())
                std::remove(tmp_video.c_str());
            camera_destroy(cam);
            return 1;
        }
    }
    lcm_t *lcm = nullptr;
    if (use_lcm) {
        lcm = lcm_create(lcm_url.empty() ? nullptr : lcm_url.c_str());
        if (!lcm) {
            std::fprintf(stderr, "drl-camera: cannot open LCM '%s'\n", lcm_url.c_str());
            writer.release();
            if (!tmp_video.empty())
                std::remove(tmp_video.c_str());
            camera_destroy(cam);
            return 1;
        }
    }
    FILE *tf = nullptr;
    io_atomic_t truth_out;
    if (!truth.empty()) {
        if (io_atomic_open(&truth_out, truth.c_str()) != 0) {
            std::fprintf(stderr, "drl-camera: --truth %s: %s\n", truth.c_str(),
                         std::strerror(errno));
            writer.release();
            if (!tmp_video.empty())
                std::remove(tmp_video.c_str());
            if (lcm)
                lcm_destroy(lcm);
            camera_destroy(cam);
            return 1;
        }
        tf = truth_out.f;
        std::fprintf(tf, "frame,utime,robot_present,robot_x,robot_y,robot_theta,"
                         "ball_present,ball_x,ball_y\n");
    }
    cv::RNG rng(cfg.seed);
    std::vector<uint8_t> jpeg;
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < frames; i++) {
        camera_scene_t sc;
        std::memset(&sc, 0, sizeof sc);
        if (script == "drive") {
            script_drive(i, frames, &sc);
            script_drive_vel(i, frames, fps, &sc);
        } else if (script == "random") {
            script_random(rng, &sc);
        } else if (script == "still") {
            script_still(&sc);
        }
        camera_render(cam, &sc, (uint64_t)i, img.data, img.step);
        const int64_t utime = (int64_t)std::llround(i * 1e6 / fps);
        if (writer.isOpened())
            writer.write(img);
        if (i == 0 && !png.empty()) {
            std::vector<uint8_t> buf;
            if (!cv::imencode(".png", img, buf) || io_write_file(png.c_str(), buf.data(), buf.size())) {
                std::fprintf(stderr, "drl-camera: writing --png %s failed: %s\n", png.c_str(),
                             std::strerror(errno));
                writer.release();
                if (!tmp_video.empty())
                    std::remove(tmp_video.c_str());
                if (tf)
                    io_atomic_abort(&truth_out);
                if (lcm)
                    lcm_destroy(lcm);
                camera_destroy(cam);
                return 1;
            }
        }
        if (tf)
            std::fprintf(tf, "%d,%lld,%d,%.6f,%.6f,%.6f,%d,%.6f,%.6f\n", i, (long long)utime,
                         sc.robot_present, sc.robot.x, sc.robot.y, sc.robot.theta,
                         sc.ball_present, sc.ball.x, sc.ball.y);
        if (lcm) {
            if (realtime)
                std::this_thread::sleep_until(t0 + std::chrono::microseconds(utime));
            drl_image_t msg;
            msg.utime = utime;
            msg.seq = i;
            msg.width = (int16_t)img.cols;
            msg.height = (int16_t)img.rows;
            if (jpeg_q) {
                cv::imencode(".jpg", img, jpeg, {cv::IMWRITE_JPEG_QUALITY, jpeg_q});
                msg.row_stride = 0;
                msg.pixelformat = DRL_IMAGE_T_FORMAT_JPEG;
                msg.size = (int32_t)jpeg.size();
                msg.data = jpeg.data();
            } else {
                msg.row_stride = (int32_t)img.step;
                msg.pixelformat = DRL_IMAGE_T_FORMAT_BGR8;
                msg.size = (int32_t)(img.step * img.rows);
                msg.data = img.data;
            }
            if (drl_image_t_publish(lcm, channel.c_str(), &msg) != 0)
                std::fprintf(stderr, "drl-camera: publish failed at frame %d\n", i);
        }
    }
    int rc = 0;
    if (tf && io_atomic_commit(&truth_out) != 0) {
        std::fprintf(stderr, "drl-camera: writing --truth %s failed: %s\n", truth.c_str(),
                     std::strerror(errno));
        rc = 1;
    }
    if (writer.isOpened() && finish_video(writer, tmp_video, out_video, frames) != 0)
        rc = 1;
    if (lcm)
        lcm_destroy(lcm);
    camera_destroy(cam);
    return rc;
}
