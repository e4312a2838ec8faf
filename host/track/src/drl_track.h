/* drl-track, the program (not the library): the options main.cpp parses and checks, the modes it
 * dispatches to, one file each, and the functions they share.
 *
 *   mode_intrinsics.cpp  --calibrate-intrinsics: intrinsics from chessboard frames
 *   mode_calibrate.cpp   --calibrate: the camera model from one still frame (and its colours)
 *   mode_check.cpp       --check: a config's field lines, samples and poses drawn on an image
 *   mode_colours.cpp     --sample-colours alone: the colour windows into a copy of a config
 *   mode_track.cpp       tracking: frames from a device, video, images or LCM, results out
 *   click.cpp            --click, --click-colours: points clicked in a window
 *   cli_track.cpp        frames in (captures, stills, folders), results out, messages
 *
 * A mode returns the program's exit status: 0 ok, 1 a run-time error (said on stderr as
 * "drl-track: ..."), 2 a usage error. */
#ifndef TRACK_DRL_TRACK_H
#define TRACK_DRL_TRACK_H

#include <csignal>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <lcm/lcm.h>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "drl_channels.h"
#include "track/track_config.h"
#include "track/track_tracker.h"

/* The command line, as main parsed it (the options of --help). */
struct track_options_t {
    std::string config_path, calibrate_out, device, video, image, image_channel = DRL_CHANNEL_IMAGE;
    std::string track_channel = DRL_CHANNEL_TRACK, lcm_in, lcm_out, images_dir, intrinsics_path;
    std::string csv_path, check_config, png_out, out_path, intr_out;
    std::string command; /* the command as typed (command_line), for the configs written */
    bool have_lcm_in = false, have_lcm_out = false, publish = true, print = false, quiet = false;
    bool click = false, sample = false, have_corners = false, click_colours = false;
    bool have_colours_at = false, tangential = false, centred_principal = false;
    double camera_height = 0, square = 0;
    double corners[4][2] = {}, colours_at[3][2] = {}; /* (u, v) px: --corners, --colours-at */
    int board_cols = 0, board_rows = 0;
    long max_frames = -1;
    int threads = 1;
};

/* A capture's next frame. A video whose compressed frames are JPEGs (MJPG, in AVI, MKV or
 * MOV, whatever its fourcc says) is read as those frames (CAP_PROP_FORMAT -1) and decoded by
 * track_jpeg_decode: the pixels drl.image_t JPEGs and drl-track-bench give, at less cost than
 * FFmpeg's decoder and colour conversion (whose chroma is not interpolated). Other videos and
 * devices give OpenCV's frames. next(): 1 a frame; 0 the end; -1 a frame that does not decode
 * (reason in *why). */
class frame_source_t {
public:
    void start(cv::VideoCapture *cap, const std::string &video);
    int next(cv::Mat *frame, std::string *why);
    /* The last frame's time in the video, us: OpenCV's position, which its FFmpeg reader only
     * keeps while it decodes; for compressed frames the frame index over the frame rate. */
    int64_t video_utime() const;

private:
    cv::VideoCapture *cap_ = nullptr;
    bool raw_jpeg_ = false, pending_ = false;
    cv::Mat packet_;
};

/* The frames of the one source given: a capture (device or video), a still image, or LCM. */
struct track_inputs_t {
    cv::VideoCapture cap;
    frame_source_t source; /* started on cap when it is open */
    cv::Mat still;         /* --image */
    lcm_t *lin = nullptr;  /* --lcm-in */
};

/* Opens the source of o into *in (the device at the config's size unless calibrating). Returns
 * 0, or 1 after saying why on stderr. */
int open_inputs(const track_options_t &o, const track_config_t &cfg, track_inputs_t *in);

/* cli_track.cpp */
extern volatile std::sig_atomic_t g_stop; /* set by SIGINT and SIGTERM (on_signal) */
void on_signal(int);
int64_t now_us();
/* "drl-track: msg" on stderr; returns 1 (the run-time error's exit status). */
int die(const std::string &msg);
extern const char *const PRINT_HEADER, *const CSV_HEADER;
void csv_result(FILE *f, int32_t seq, int64_t utime, const track_result_t &r);
void print_result(int32_t seq, int64_t utime, const track_result_t &r);
/* Images (.png, .jpg, .jpeg, .bmp) of a folder, by name; false with the reason in *why. */
bool list_images(const std::string &dir, std::vector<std::string> *out, std::string *why);
/* Opens a V4L2 device ("device") or video ("video"); false with a message saying why not.
 * need_size: a device must give the config's image size. */
bool open_capture(const std::string &kind, const std::string &path, const track_config_t &cfg,
                  bool need_size, cv::VideoCapture *cap, std::string *why);
/* The command as typed, for the config it writes: the program's own name without its folder,
 * arguments with spaces or quotes single-quoted. */
std::string command_line(int argc, char **argv);

/* click.cpp: the user clicks task.n points in a window (see click_task_t). */
struct click_task_t {
    const char *opt;    /* "--click" */
    const char *alt;    /* the option that gives the same by numbers: "--corners" */
    const char *intro;  /* "the field's four corners" */
    const char *item;   /* "corner" */
    int n;
    const char *const *names;
};
extern const click_task_t CLICK_CORNERS, CLICK_COLOURS;
bool click_points(const cv::Mat &frame, const click_task_t &t, double (*out)[2], std::string *why);

/* mode_colours.cpp: --sample-colours on a frame into *cfg: the search, or the pixels
 * --colours-at or --click-colours give. False with the reason in *why. */
bool sample_colours(const track_options_t &o, const cv::Mat &frame, track_config_t *cfg,
                    std::string *report, std::string *why);

/* The modes. */
int mode_intrinsics(const track_options_t &o);
int mode_calibrate(const track_options_t &o, track_config_t *cfg, track_inputs_t *in);
int mode_check(const track_options_t &o, const track_config_t &cfg, const track_inputs_t &in);
int mode_sample_colours(const track_options_t &o, track_config_t *cfg, track_inputs_t *in);
int mode_track(const track_options_t &o, const track_config_t &cfg, track_inputs_t *in);

#endif
