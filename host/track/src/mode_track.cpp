/* drl-track's tracking mode: every frame of the source (a device, a video, one image or
 * drl.image_t messages on LCM) through the tracker, published as drl.track_t and optionally
 * printed (--print) or written (--csv), with the counts at the end (see drl_track.h). */
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include <lcm/lcm.h>
#include <opencv2/core.hpp>

#include "cli/io.h"
#include "drl_track.h"
#include "track/track_lcm.h"
#include "track/track_tracker.h"

namespace {

/* The run's outputs and state: the CSV file, the LCM it publishes on, the runner. */
struct track_run_t {
    const track_options_t &o;
    track_runner_t &runner;
    FILE *csv;
    int64_t last_malformed = 0;

    /* Says a malformed frame once (unless --quiet). */
    void report_malformed()
    {
        if (runner.counts().malformed != last_malformed && !o.quiet)
            std::fprintf(stderr, "drl-track: dropped a malformed frame: %s\n",
                         runner.last_error().c_str());
        last_malformed = runner.counts().malformed;
    }
    /* A signal came, or --max-frames frames went through. */
    bool done() const
    {
        return g_stop || (o.max_frames >= 0 &&
                          runner.counts().processed + runner.counts().malformed >= o.max_frames);
    }
};

/* The CSV file with its header (--csv) and the header of --print. Returns 0, or 1 after saying
 * why. */
int open_csv(const track_options_t &o, FILE **csv)
{
    *csv = nullptr;
    if (!o.csv_path.empty()) {
        *csv = std::fopen(o.csv_path.c_str(), "w");
        if (!*csv)
            return die("cannot write " + o.csv_path + ": " + std::strerror(errno));
        std::fputs(CSV_HEADER, *csv);
    }
    if (o.print)
        std::fputs(PRINT_HEADER, stdout);
    return 0;
}

/* Where to publish: the --lcm-in LCM unless --lcm-out says otherwise; NULL with
 * --no-publish. Returns 0, or 1 after saying why. */
int open_publisher(const track_options_t &o, lcm_t *lin, lcm_t **lout)
{
    *lout = nullptr;
    if (!o.publish)
        return 0;
    if (!o.have_lcm_out && o.have_lcm_in) {
        *lout = lin;
        return 0;
    }
    *lout = lcm_create(o.lcm_out.empty() ? nullptr : o.lcm_out.c_str());
    if (!*lout)
        return die("cannot open LCM '" + o.lcm_out + "' for output (use --no-publish to "
                   "only --print)");
    return 0;
}

/* drl.image_t messages on LCM until the log ends, the provider fails or the run is done. */
void track_messages(track_run_t *run, lcm_t *lin)
{
    struct ctx_t {
        track_runner_t *runner;
        bool print;
        FILE *csv;
    } ctx = {&run->runner, run->o.print, run->csv};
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
    lcm_subscription_t *s = lcm_subscribe(lin, run->o.image_channel.c_str(), h, &ctx);
    while (!run->done()) {
        int st = lcm_handle_timeout(lin, 200);
        if (st < 0)
            break;  /* end of a log file, or the provider failed */
        run->report_malformed();
    }
    lcm_unsubscribe(lin, s);
}

/* The still image once, or the capture's frames to their end. Returns 0, or 1 after saying
 * why (a source without a single frame). */
int track_frames(track_run_t *run, track_inputs_t *in)
{
    std::string why;
    track_result_t res;
    cv::Mat frame;
    int32_t seq = 0;
    while (!run->done()) {
        int64_t utime;
        if (!in->still.empty()) {
            if (seq > 0)
                break;
            frame = in->still;
            utime = 0;
        } else {
            const int got = in->source.next(&frame, &why);
            if (got == 0) {
                if (seq == 0)
                    return die("the source gave no frames");
                break;
            }
            if (got < 0) {
                run->runner.on_malformed(seq, why);
                run->report_malformed();
                seq++;
                continue;
            }
            utime = !run->o.video.empty() ? in->source.video_utime() : now_us();
        }
        if (run->runner.on_frame(frame, utime, seq, &res) == TRACK_OK) {
            if (run->o.print)
                print_result(seq, utime, res);
            if (run->csv)
                csv_result(run->csv, seq, utime, res);
        }
        run->report_malformed();
        seq++;
    }
    return 0;
}

}  // namespace

int mode_track(const track_options_t &o, const track_config_t &cfg, track_inputs_t *in)
{
    FILE *csv;
    lcm_t *lout;
    if (open_csv(o, &csv) != 0 || open_publisher(o, in->lin, &lout) != 0)
        return 1;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);

    track_tracker_t tracker(cfg);
    track_runner_t runner(&tracker, lout, o.track_channel.c_str());
    track_run_t run{o, runner, csv};
    const double t0 = io_now();
    if (in->lin)
        track_messages(&run, in->lin);
    else if (track_frames(&run, in) != 0)
        return 1;
    double secs = io_now() - t0;
    const track_counts_t &c = runner.counts();
    if (!o.quiet) {
        double n = c.processed > 0 ? (double)c.processed : 1.0;
        std::fprintf(stderr,
                     "drl-track: %lld frames processed (%.1f per s), %lld malformed, %lld "
                     "dropped; robot seen in %.1f%%, ball in %.1f%%\n",
                     (long long)c.processed, secs > 0 ? c.processed / secs : 0.0,
                     (long long)c.malformed, (long long)c.dropped, 100.0 * c.robot_seen / n,
                     100.0 * c.ball_seen / n);
    }
    if (csv && io_close(csv) != 0)
        return die("writing " + o.csv_path + " failed: " + std::strerror(errno));
    if (lout && lout != in->lin)
        lcm_destroy(lout);
    if (in->lin)
        lcm_destroy(in->lin);
    if (c.processed == 0 && c.malformed > 0)
        return die("no frame could be used: " + runner.last_error());
    return 0;
}
