/* drl-track's message side: see track/track_lcm.h. */
#include "track/track_lcm.h"

#include "track/track_jpeg.h"

#include <sys/time.h>

#include <cstring>
#include <vector>

#include "drl_channels.h"

namespace {

bool bad(std::string *why, const std::string &msg)
{
    if (why)
        *why = msg;
    return false;
}

int64_t now_us()
{
    struct timeval tv;
    gettimeofday(&tv, nullptr);
    return (int64_t)tv.tv_sec * 1000000 + tv.tv_usec;
}

}  // namespace

int track_image_from_msg(const drl_image_t *m, cv::Mat *bgr, std::string *why)
{
    if (!m || !bgr)
        return TRACK_ERR_ARG;
    const int w = m->width, h = m->height;
    if (w < 1 || h < 1 || w > 8192 || h > 8192) {
        bad(why, "image size " + std::to_string(w) + " x " + std::to_string(h) + " out of range");
        return TRACK_ERR_MALFORMED;
    }
    if (m->size < 0 || (m->size > 0 && !m->data)) {
        bad(why, "negative size or missing data");
        return TRACK_ERR_MALFORMED;
    }
    switch (m->pixelformat) {
    case DRL_IMAGE_T_FORMAT_BGR8:
        if (m->row_stride < 3 * w || (int64_t)m->size != (int64_t)m->row_stride * h) {
            bad(why, "BGR8 " + std::to_string(w) + " x " + std::to_string(h) + ": row_stride " +
                         std::to_string(m->row_stride) + ", size " + std::to_string(m->size) +
                         " do not fit");
            return TRACK_ERR_MALFORMED;
        }
        *bgr = cv::Mat(h, w, CV_8UC3, m->data, (size_t)m->row_stride);
        return TRACK_OK;
    case DRL_IMAGE_T_FORMAT_JPEG: {
        std::string jwhy;
        if (track_jpeg_decode(m->data, (size_t)m->size, bgr, &jwhy) != TRACK_OK) {
            bad(why, jwhy);
            return TRACK_ERR_MALFORMED;
        }
        if (bgr->cols != w || bgr->rows != h) {
            bad(why, "JPEG decodes to " + std::to_string(bgr->cols) + " x " +
                         std::to_string(bgr->rows) + ", the message says " + std::to_string(w) +
                         " x " + std::to_string(h));
            return TRACK_ERR_MALFORMED;
        }
        return TRACK_OK;
    }
    case DRL_IMAGE_T_FORMAT_GRAY8:
        bad(why, "GRAY8 image: the tracker needs colour");
        return TRACK_ERR_MALFORMED;
    default:
        bad(why, "unknown pixelformat " + std::to_string(m->pixelformat));
        return TRACK_ERR_MALFORMED;
    }
}

namespace {

uint64_t be(const uint8_t *p, int n)
{
    uint64_t v = 0;
    for (int i = 0; i < n; i++)
        v = (v << 8) | p[i];
    return v;
}

}  // namespace

int track_image_view(const void *buf, size_t len, drl_image_t *view, std::string *why)
{
    /* Layout (LCM, big-endian): fingerprint 8, utime 8, seq 4, width 2, height 2,
     * row_stride 4, pixelformat 1, size 4, data[size]. Checked by hand before anything is
     * allocated: the generated decoder would malloc a negative or huge size first. */
    const size_t HEADER = 8 + 8 + 4 + 2 + 2 + 4 + 1 + 4;
    const uint8_t *p = static_cast<const uint8_t *>(buf);
    if (!buf || !view)
        return TRACK_ERR_ARG;
    if (len < HEADER) {
        bad(why, "drl.image_t message of " + std::to_string(len) + " bytes is too short");
        return TRACK_ERR_MALFORMED;
    }
    if ((int64_t)be(p, 8) != __drl_image_t_get_hash()) {
        bad(why, "not a drl.image_t message (fingerprint differs)");
        return TRACK_ERR_MALFORMED;
    }
    view->utime = (int64_t)be(p + 8, 8);
    view->seq = (int32_t)(uint32_t)be(p + 16, 4);
    view->width = (int16_t)(uint16_t)be(p + 20, 2);
    view->height = (int16_t)(uint16_t)be(p + 22, 2);
    view->row_stride = (int32_t)(uint32_t)be(p + 24, 4);
    view->pixelformat = (int8_t)p[28];
    view->size = (int32_t)(uint32_t)be(p + 29, 4);
    if (view->size < 0 || (size_t)view->size != len - HEADER) {
        bad(why, "drl.image_t says " + std::to_string(view->size) + " data bytes, message has " +
                     std::to_string(len - HEADER));
        return TRACK_ERR_MALFORMED;
    }
    view->data = const_cast<uint8_t *>(p + HEADER);
    return TRACK_OK;
}

track_runner_t::track_runner_t(track_tracker_t *tracker, lcm_t *out, const char *track_channel)
    : tracker_(tracker), out_(out), channel_(track_channel ? track_channel : DRL_CHANNEL_TRACK),
      last_seq_(-1), sub_lcm_(nullptr), sub_(nullptr)
{
    std::memset(&counts_, 0, sizeof counts_);
}

track_runner_t::~track_runner_t()
{
    if (sub_lcm_ && sub_)
        lcm_unsubscribe(sub_lcm_, sub_);
}

int track_runner_t::on_frame(const cv::Mat &bgr, int64_t frame_utime, int32_t seq,
                             track_result_t *res)
{
    track_result_t local;
    track_result_t *r = res ? res : &local;
    if (last_seq_ >= 0 && seq > last_seq_ + 1)
        counts_.dropped += seq - last_seq_ - 1;
    if (seq > last_seq_ || seq == 0)
        last_seq_ = seq;
    if (tracker_->process(bgr, r) != TRACK_OK) {
        counts_.malformed++;
        last_error_ = "image is " + std::to_string(bgr.cols) + " x " + std::to_string(bgr.rows) +
                      " (type " + std::to_string(bgr.type()) + "), config wants " +
                      std::to_string(tracker_->config().width) + " x " +
                      std::to_string(tracker_->config().height) + " BGR";
        return TRACK_ERR_MALFORMED;
    }
    counts_.processed++;
    counts_.robot_seen += r->robot_seen;
    counts_.ball_seen += r->ball_seen;
    if (out_) {
        drl_track_t m;
        std::memset(&m, 0, sizeof m);
        m.utime = now_us();
        m.frame_utime = frame_utime;
        m.frame_seq = seq;
        m.robot_seen = r->robot_seen;
        m.robot_x = r->robot.x;
        m.robot_y = r->robot.y;
        m.robot_theta = r->robot.theta;
        m.ball_seen = r->ball_seen;
        m.ball_x = r->ball.x;
        m.ball_y = r->ball.y;
        m.front_area_px = (float)r->front_area_px;
        m.back_area_px = (float)r->back_area_px;
        m.ball_area_px = (float)r->ball_area_px;
        m.patch_distance_m = (float)r->patch_distance_m;
        m.frames_processed = (int32_t)counts_.processed;
        m.frames_malformed = (int32_t)counts_.malformed;
        m.frames_dropped = (int32_t)counts_.dropped;
        drl_track_t_publish(out_, channel_.c_str(), &m);
    }
    return TRACK_OK;
}

int track_runner_t::on_image_bytes(const void *data, size_t size, track_result_t *res)
{
    drl_image_t m;
    int st = track_image_view(data, size, &m, &last_error_);
    if (st == TRACK_OK)
        st = track_image_from_msg(&m, &frame_, &last_error_);
    if (st != TRACK_OK) {
        counts_.malformed++;
        return TRACK_ERR_MALFORMED;
    }
    return on_frame(frame_, m.utime, m.seq, res);
}

void track_runner_t::on_malformed(int32_t seq, const std::string &why)
{
    counts_.malformed++;
    last_error_ = why;
    if (seq > last_seq_)
        last_seq_ = seq;
}

void track_runner_t::handler(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    static_cast<track_runner_t *>(user)->on_image_bytes(rbuf->data, rbuf->data_size, nullptr);
}

int track_runner_t::subscribe(lcm_t *in, const char *image_channel)
{
    if (!in || !image_channel || sub_)
        return TRACK_ERR_ARG;
    sub_ = lcm_subscribe(in, image_channel, &track_runner_t::handler, this);
    if (!sub_)
        return TRACK_ERR_ARG;
    sub_lcm_ = in;
    return TRACK_OK;
}
