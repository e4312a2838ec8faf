/* drl-camera: renders a scripted scene with the synthetic overhead camera and writes it to a
 * video file, PNG snapshots, and/or publishes it as drl.image_t on LCM. See --help. */
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "drl_image_t.h"
#include "sim/camera.h"

namespace {

const char *USAGE =
    "usage: drl-camera [options]\n"
    "Renders frames of the ball-pushing field from the synthetic overhead camera (640 x 480 BGR).\n"
    "Outputs (at least one):\n"
    "  --out FILE.avi       write a video (MJPG; --codec ffv1 for lossless, use .mkv or .avi)\n"
    "  --lcm URL            publish drl.image_t on LCM (e.g. udpm://239.255.76.67:7667?ttl=0,\n"
    "                       file:///tmp/cam.lcmlog?mode=w); \"\" means LCM's default URL\n"
    "  --png FILE.png       write the first frame as PNG (e.g. for drl-track --calibrate)\n"
    "  --truth FILE.csv     write the true scene of every frame (field frame, m and rad)\n"
    "Scene:\n"
    "  --script NAME        drive (default): the robot drives an arc to the ball and pushes it\n"
    "                       towards the goal; random: a random robot pose and ball per frame;\n"
    "                       empty: the field alone\n"
    "  --frames N           number of frames (default 300)\n"
    "  --fps F              frame rate, for utime and the video (default 30)\n"
    "  --seed S             seed of the noise and of the random script (default 1)\n"
    "Camera (defaults from camera_default_config()):\n"
    "  --noise SIGMA --blur SIGMA --tilt DEG --height M --gradient G\n"
    "LCM:\n"
    "  --channel NAME       channel (default DRL_IMAGE)\n"
    "  --jpeg Q             publish JPEG of quality Q instead of raw BGR\n"
    "  --realtime           publish at --fps instead of as fast as possible\n"
    "  -h, --help           this text\n";

bool parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = std::strtod(s, &end);
    if (errno || end == s || *end)
        return false;
    *out = v;
    return true;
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

int main(int argc, char **argv)
{
    camera_config_t cfg = camera_default_config();
    std::string out_video, lcm_url, png, truth, script = "drive", channel = "DRL_IMAGE";
    std::string codec = "mjpg";
    bool use_lcm = false, realtime = false;
    int frames = 300, jpeg_q = 0;
    double fps = 30.0;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        auto need = [&](const char *what) -> const char * {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "drl-camera: %s needs %s\n", a.c_str(), what);
                std::exit(2);
            }
            return argv[++i];
        };
        auto num = [&](const char *what) {
            const char *s = need(what);
            double v;
            if (!parse_double(s, &v)) {
                std::fprintf(stderr, "drl-camera: %s: not a number: '%s'\n", a.c_str(), s);
                std::exit(2);
            }
            return v;
        };
        if (a == "-h" || a == "--help") {
            std::fputs(USAGE, stdout);
            return 0;
        } else if (a == "--out") {
            out_video = need("a file name");
        } else if (a == "--codec") {
            codec = need("mjpg or ffv1");
        } else if (a == "--lcm") {
            lcm_url = need("a URL");
            use_lcm = true;
        } else if (a == "--png") {
            png = need("a file name");
        } else if (a == "--truth") {
            truth = need("a file name");
        } else if (a == "--script") {
            script = need("drive, random or empty");
        } else if (a == "--frames") {
            frames = (int)num("a count");
        } else if (a == "--fps") {
            fps = num("frames per second");
        } else if (a == "--seed") {
            cfg.seed = (uint64_t)num("a seed");
        } else if (a == "--noise") {
            cfg.noise_sigma = num("grey levels");
        } else if (a == "--blur") {
            cfg.blur_sigma_px = num("pixels");
        } else if (a == "--tilt") {
            cfg.tilt_deg = num("degrees");
        } else if (a == "--height") {
            cfg.pos_z = num("metres");
        } else if (a == "--gradient") {
            cfg.light_gradient = num("a fraction");
        } else if (a == "--channel") {
            channel = need("a channel name");
        } else if (a == "--jpeg") {
            jpeg_q = (int)num("a quality 1..100");
        } else if (a == "--realtime") {
            realtime = true;
        } else {
            std::fprintf(stderr, "drl-camera: unknown option '%s' (see --help)\n", a.c_str());
            return 2;
        }
    }
    if (out_video.empty() && !use_lcm && png.empty() && truth.empty()) {
        std::fprintf(stderr, "drl-camera: no output: give --out, --lcm, --png or --truth\n");
        return 2;
    }
    if (frames < 1 || !(fps > 0) || (jpeg_q && (jpeg_q < 1 || jpeg_q > 100))) {
        std::fprintf(stderr, "drl-camera: --frames >= 1, --fps > 0, --jpeg 1..100\n");
        return 2;
    }
    if (script != "drive" && script != "random" && script != "empty") {
        std::fprintf(stderr, "drl-camera: unknown script '%s' (drive, random, empty)\n",
                     script.c_str());
        return 2;
    }
    camera_t *cam;
    if (camera_create(&cfg, &cam) != CAMERA_OK) {
        std::fprintf(stderr, "drl-camera: bad camera settings\n");
        return 2;
    }
    cv::Mat img(cfg.height, cfg.width, CV_8UC3);
    cv::VideoWriter writer;
    if (!out_video.empty()) {
        int fourcc = codec == "ffv1" ? cv::VideoWriter::fourcc('F', 'F', 'V', '1')
                                     : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
        if (!writer.open(out_video, cv::CAP_FFMPEG, fourcc, fps, img.size(), true)) {
            std::fprintf(stderr, "drl-camera: cannot write video '%s' (codec %s)\n",
                         out_video.c_str(), codec.c_str());
            return 1;
        }
    }
    lcm_t *lcm = nullptr;
    if (use_lcm) {
        lcm = lcm_create(lcm_url.empty() ? nullptr : lcm_url.c_str());
        if (!lcm) {
            std::fprintf(stderr, "drl-camera: cannot open LCM '%s'\n", lcm_url.c_str());
            return 1;
        }
    }
    FILE *tf = nullptr;
    if (!truth.empty()) {
        tf = std::fopen(truth.c_str(), "w");
        if (!tf) {
            std::fprintf(stderr, "drl-camera: %s: %s\n", truth.c_str(), std::strerror(errno));
            return 1;
        }
        std::fprintf(tf, "frame,utime,robot_present,robot_x,robot_y,robot_theta,"
                         "ball_present,ball_x,ball_y\n");
    }
    cv::RNG rng(cfg.seed);
    std::vector<uint8_t> jpeg;
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < frames; i++) {
        camera_scene_t sc;
        std::memset(&sc, 0, sizeof sc);
        if (script == "drive")
            script_drive(i, frames, &sc);
        else if (script == "random")
            script_random(rng, &sc);
        camera_render(cam, &sc, (uint64_t)i, img.data, img.step);
        const int64_t utime = (int64_t)std::llround(i * 1e6 / fps);
        if (writer.isOpened())
            writer.write(img);
        if (i == 0 && !png.empty() && !cv::imwrite(png, img)) {
            std::fprintf(stderr, "drl-camera: cannot write '%s'\n", png.c_str());
            return 1;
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
    if (tf)
        std::fclose(tf);
    if (lcm)
        lcm_destroy(lcm);
    camera_destroy(cam);
    return 0;
}
