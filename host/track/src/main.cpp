/* drl-track: the overhead-camera tracker program (over drl_track). main parses and checks the
 * command line and dispatches to one mode (drl_track.h lists the files). See --help. */
#include <getopt.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

#include <opencv2/core.hpp>

#include "cli/cli.h"
#include "cli/io.h"
#include "drl_channels.h"
#include "drl_track.h"
#include "track/track_config.h"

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
    "  --centred-principal   self-calibration holds the principal point (the centre of the\n"
    "                        lens's distortion) at the image centre (default: fitted, held\n"
    "                        within about 3 % of the image width of the centre)\n"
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

/* The options into *o (exit 2 with cli's message for a malformed one). Returns -1 to go on,
 * else the exit status. */
int parse_options(int argc, char **argv, track_options_t *o)
{
    enum {
        O_CONFIG = 256, O_CALIBRATE, O_CAMH, O_DEVICE, O_VIDEO, O_IMAGE, O_IMAGES, O_LCMIN,
        O_IMGCH, O_LCMOUT, O_TRKCH, O_NOPUB, O_PRINT, O_CSV, O_MAXF, O_THREADS, O_QUIET,
        O_INTR, O_CORNERS, O_CLICK, O_SAMPLE, O_OUT, O_CHECK, O_PNG, O_CALINTR, O_BOARD, O_SQUARE,
        O_COLAT, O_CLICKCOL, O_TANG, O_CENTRED
    };
    static const struct option opts[] = {
        {"help", no_argument, nullptr, 'h'},
        {"config", required_argument, nullptr, O_CONFIG},
        {"calibrate", required_argument, nullptr, O_CALIBRATE},
        {"camera-height", required_argument, nullptr, O_CAMH},
        {"tangential", no_argument, nullptr, O_TANG},
        {"centred-principal", no_argument, nullptr, O_CENTRED},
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
    int opt;
    while ((opt = cli_getopt(PROG, USAGE, argc, argv, opts, nullptr)) != -1) {
        switch (opt) {
        case O_CONFIG: o->config_path = optarg; break;
        case O_CALIBRATE: o->calibrate_out = optarg; break;
        case O_CAMH: o->camera_height = number("--camera-height", optarg, 0.2, 20); break;
        case O_TANG: o->tangential = true; break;
        case O_CENTRED: o->centred_principal = true; break;
        case O_DEVICE: o->device = optarg; break;
        case O_VIDEO: o->video = optarg; break;
        case O_IMAGE: o->image = optarg; break;
        case O_IMAGES: o->images_dir = optarg; break;
        case O_LCMIN: o->lcm_in = optarg; o->have_lcm_in = true; break;
        case O_IMGCH: o->image_channel = optarg; break;
        case O_LCMOUT: o->lcm_out = optarg; o->have_lcm_out = true; break;
        case O_TRKCH: o->track_channel = optarg; break;
        case O_NOPUB: o->publish = false; break;
        case O_PRINT: o->print = true; break;
        case O_CSV: o->csv_path = optarg; break;
        case O_MAXF: o->max_frames = integer("--max-frames", optarg, 0, 1000000000000L); break;
        case O_THREADS: o->threads = (int)integer("--threads", optarg, 1, 64); break;
        case O_QUIET: o->quiet = true; break;
        case O_INTR: o->intrinsics_path = optarg; break;
        case O_CORNERS:
            /* u0,v0,u1,v1,u2,v2,u3,v3: corners[i] = (u_i, v_i). */
            if (cli_doubles(PROG, "--corners", optarg, 8, -1e5, 1e5, &o->corners[0][0]) != 0)
                return 2;
            o->have_corners = true;
            break;
        case O_CLICK: o->click = true; break;
        case O_SAMPLE: o->sample = true; break;
        case O_COLAT:
            /* fu,fv,bu,bv,au,av: colours_at[k] = (u_k, v_k), front, back, ball. */
            if (cli_doubles(PROG, "--colours-at", optarg, 6, 0, 1e5, &o->colours_at[0][0]) != 0)
                return 2;
            o->have_colours_at = o->sample = true;
            break;
        case O_CLICKCOL: o->click_colours = o->sample = true; break;
        case O_OUT: o->out_path = optarg; break;
        case O_CHECK: o->check_config = optarg; break;
        case O_PNG: o->png_out = optarg; break;
        case O_CALINTR: o->intr_out = optarg; break;
        case O_BOARD: {
            char x = 0, tail = 0;
            if (std::sscanf(optarg, "%d%c%d%c", &o->board_cols, &x, &o->board_rows, &tail) != 3 ||
                (x != 'x' && x != 'X') || o->board_cols < 3 || o->board_cols > 50 || o->board_rows < 3 ||
                o->board_rows > 50)
                usage_error(std::string("--chessboard: want COLSxROWS inner corners, 3..50 each "
                                        "(e.g. 9x6), got '") + optarg + "'");
            break;
        }
        case O_SQUARE: o->square = number("--square", optarg, 0.001, 1); break;
        }
    }
    return -1;
}

/* Which options go together, the one source, the output folders. Returns -1 to go on, else the
 * exit status (usage errors exit 2 from here). */
int check_options(int argc, char **argv, track_options_t *o)
{
    /* --check CONFIG IMAGE: the image may come as the positional argument. */
    if (!o->check_config.empty() && o->image.empty() && optind < argc)
        o->image = argv[optind++];
    if (optind < argc)
        usage_error(std::string("unexpected argument '") + argv[optind] + "'");
    const int modes = !o->calibrate_out.empty() + !o->check_config.empty() + !o->intr_out.empty() +
                      (o->sample && o->calibrate_out.empty());
    if (modes > 1)
        usage_error("give one of --calibrate, --sample-colours (alone), --check, "
                    "--calibrate-intrinsics");
    if (o->have_corners && o->click)
        usage_error("--corners and --click both give the corners: choose one");
    if (o->have_colours_at && o->click_colours)
        usage_error("--colours-at and --click-colours both say where the patches and the ball "
                    "are: choose one");
    if ((o->have_corners || o->click || !o->intrinsics_path.empty() || o->camera_height > 0 ||
         o->tangential || o->centred_principal) &&
        o->calibrate_out.empty())
        usage_error("--corners, --click, --intrinsics, --camera-height, --tangential and "
                    "--centred-principal go with --calibrate");
    if (o->tangential && !o->intrinsics_path.empty())
        usage_error("--tangential is for self-calibration; with --intrinsics, p1 and p2 come "
                    "from the intrinsics file");
    if (o->centred_principal && !o->intrinsics_path.empty())
        usage_error("--centred-principal is for self-calibration; with --intrinsics, the "
                    "principal point comes from the intrinsics file");
    if (!o->intr_out.empty() && (o->board_cols == 0 || !(o->square > 0)))
        usage_error("--calibrate-intrinsics needs --chessboard COLSxROWS and --square M");
    if (o->sample && o->calibrate_out.empty() && (o->out_path.empty() || o->config_path.empty()))
        usage_error("--sample-colours without --calibrate needs --config CAL.yml and --out OUT.yml");
    if (!o->check_config.empty()) {
        if (o->image.empty())
            usage_error("--check CONFIG.yml IMAGE: give the image (a still frame)");
        o->config_path = o->check_config;
    }
    int nsrc = !o->device.empty() + !o->video.empty() + !o->image.empty() + o->have_lcm_in + !o->images_dir.empty();
    if (nsrc != 1) {
        std::fprintf(stderr, "drl-track: give exactly one source: --device, --video, --image, "
                             "--images or --lcm-in (see --help)\n");
        return 2;
    }
    if (!o->images_dir.empty() && o->intr_out.empty())
        usage_error("--images (a folder) is for --calibrate-intrinsics");
    if (!o->intr_out.empty() && o->video.empty() && o->images_dir.empty())
        usage_error("--calibrate-intrinsics reads --video FILE or --images DIR");
    if (o->calibrate_out.empty() && o->config_path.empty() && o->intr_out.empty()) {
        std::fprintf(stderr, "drl-track: --config FILE.yml is required (make one with "
                             "--calibrate; config/track-sim.yml fits drl-camera)\n");
        return 2;
    }
    /* A missing output folder is created (and said); one that cannot be is a run-time error. */
    const std::pair<const char *, const std::string *> outputs[] = {
        {"--calibrate", &o->calibrate_out}, {"--csv", &o->csv_path}, {"--png", &o->png_out},
        {"--out", &o->out_path}, {"--calibrate-intrinsics", &o->intr_out}};
    for (const auto &out : outputs)
        if (!out.second->empty() && cli_output_file(PROG, out.first, out.second->c_str()) != 0)
            return 1;
    return -1;
}

}  // namespace

int main(int argc, char **argv)
{
    io_init("drl-track");
    track_options_t o;
    int status = parse_options(argc, argv, &o);
    if (status < 0)
        status = check_options(argc, argv, &o);
    if (status >= 0)
        return status;
    o.command = command_line(argc, argv);
    cv::setNumThreads(o.threads);
    if (!o.intr_out.empty())
        return mode_intrinsics(o);

    track_config_t cfg = track_default_config();
    if (!o.config_path.empty()) {
        std::string why;
        if (track_config_load(o.config_path.c_str(), &cfg, &why) != TRACK_OK)
            return die("bad config: " + why);
    }
    track_inputs_t in;
    if (open_inputs(o, cfg, &in) != 0)
        return 1;
    if (!o.calibrate_out.empty())
        return mode_calibrate(o, &cfg, &in);
    if (!o.check_config.empty())
        return mode_check(o, cfg, in);
    if (o.sample)
        return mode_sample_colours(o, &cfg, &in);
    return mode_track(o, cfg, &in);
}
