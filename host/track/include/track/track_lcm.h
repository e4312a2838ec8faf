/* drl-track's message side: checks drl.image_t messages, runs the tracker on frames from any
 * source and publishes drl.track_t, keeping the counts of processed, malformed and dropped
 * frames. Separate from the other parts so the algorithm itself knows no LCM.
 *
 * Contract. Inputs: encoded drl.image_t messages (raw BGR8 or JPEG) or BGR frames with a time
 * (us) and a sequence number. Outputs: drl.track_t on the given channel (field frame of
 * sim/field.h, m and rad; the frame's time and number) and the counts. Errors: a malformed
 * message or frame is TRACK_ERR_MALFORMED, counted and dropped with its reason kept; nothing is
 * published for it. */
#ifndef TRACK_TRACK_LCM_H
#define TRACK_TRACK_LCM_H

#include <cstddef>
#include <cstdint>
#include <string>

#include <lcm/lcm.h>
#include <opencv2/core.hpp>

#include "drl_image_t.h"
#include "drl_track_t.h"
#include "track/track_tracker.h"

/* A view of an encoded drl.image_t (the bytes LCM delivers) without decoding or copying:
 * checks the fingerprint and that the size field matches the bytes there, then fills *view
 * with data pointing into buf (valid while buf is; never pass it to drl_image_t_decode_cleanup).
 * Returns TRACK_OK or TRACK_ERR_MALFORMED (reason in *why). */
int track_image_view(const void *buf, size_t len, drl_image_t *view, std::string *why);

/* Validates a decoded image message and gives a CV_8UC3 BGR view of it in *bgr: raw BGR8 is
 * wrapped without a copy (valid while msg is), JPEG is decoded (track_jpeg_decode, into *bgr's
 * own buffer when it has one of the right size). Malformed: width or height not
 * in 1..8192, BGR8 with row_stride < 3 * width or size != row_stride * height, JPEG that does
 * not decode to a colour image of width x height, GRAY8 (no colour to track), any other format.
 * Returns TRACK_OK or TRACK_ERR_MALFORMED with a reason in *why (if not NULL). */
int track_image_from_msg(const drl_image_t *msg, cv::Mat *bgr, std::string *why);

typedef struct {
    int64_t processed;  /* frames run through the tracker */
    int64_t malformed;  /* frames dropped as malformed (undecodable, bad sizes or format) */
    int64_t dropped;    /* frames missing from the sequence numbers (never arrived) */
    int64_t robot_seen, ball_seen;
} track_counts_t;

class track_runner_t {
public:
    /* Publishes on `out` (may be NULL: no publishing) on channel track_channel. The tracker
     * and lcm_t stay the caller's. */
    track_runner_t(track_tracker_t *tracker, lcm_t *out, const char *track_channel);
    ~track_runner_t();
    track_runner_t(const track_runner_t &) = delete;
    track_runner_t &operator=(const track_runner_t &) = delete;

    /* Tracks one frame and publishes the result; seq gaps count as dropped frames. Returns
     * TRACK_OK, or TRACK_ERR_MALFORMED (wrong size or type: counted, nothing published). */
    int on_frame(const cv::Mat &bgr, int64_t frame_utime, int32_t seq, track_result_t *res);
    /* One encoded drl.image_t (as it arrives from LCM): viewed, checked, tracked; malformed
     * ones are counted and dropped. */
    int on_image_bytes(const void *data, size_t size, track_result_t *res);
    /* A frame with sequence number seq that could not be decoded (e.g. a corrupt JPEG in an
     * MJPG video): counted as malformed, not as dropped. */
    void on_malformed(int32_t seq, const std::string &why);
    /* Subscribes to drl.image_t on `in` (raw subscription, so undecodable messages are counted
     * too). Returns TRACK_OK or TRACK_ERR_ARG. */
    int subscribe(lcm_t *in, const char *image_channel);

    const track_counts_t &counts() const { return counts_; }
    /* The reason the last malformed frame was dropped, for logs. */
    const std::string &last_error() const { return last_error_; }

private:
    static void handler(const lcm_recv_buf_t *rbuf, const char *channel, void *user);
    track_tracker_t *tracker_;
    lcm_t *out_;
    std::string channel_;
    track_counts_t counts_;
    std::string last_error_;
    cv::Mat frame_; /* the last frame: a view of a BGR8 message, or JPEGs decoded into one buffer */
    int64_t last_seq_;
    lcm_t *sub_lcm_;
    lcm_subscription_t *sub_;
};

#endif
