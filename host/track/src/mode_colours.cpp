/* drl-track --sample-colours: the colour windows of the front patch, the back patch and the ball
 * from one frame, alone (into a copy of --config written to --out) or for --calibrate (see
 * drl_track.h). */
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>

#include "drl_track.h"
#include "track/track_colours.h"
#include "track/track_config.h"

bool sample_colours(const track_options_t &o, const cv::Mat &frame, track_config_t *cfg,
                    std::string *report, std::string *why)
{
    double at[3][2];
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 2; i++)
            at[k][i] = o.colours_at[k][i];
    if (o.click_colours && !click_points(frame, CLICK_COLOURS, at, why))
        return false;
    const bool given = o.have_colours_at || o.click_colours;
    return track_sample_colours_at(frame, cfg, given ? at : nullptr, report, why) == TRACK_OK;
}

int mode_sample_colours(const track_options_t &o, track_config_t *cfg, track_inputs_t *in)
{
    std::string why;
    cv::Mat frame = in->still;
    if (frame.empty() && in->cap.isOpened() && in->source.next(&frame, &why) != 1)
        return die("the source gave no frame to sample colours from" +
                   (why.empty() ? std::string() : ": " + why));
    if (frame.empty())
        return die("--sample-colours reads a --image, --video or --device frame");
    std::string rep;
    if (!sample_colours(o, frame, cfg, &rep, &why))
        return die(why + " (nothing written)");
    if (track_config_save(o.out_path.c_str(), cfg, &why) != TRACK_OK)
        return die(why);
    std::fprintf(stderr, "drl-track: colours: %s; wrote %s\n", rep.c_str(), o.out_path.c_str());
    return 0;
}
