/* drl-track's click windows (--click, --click-colours; see drl_track.h). */
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "drl_track.h"

/* Click mode: the user clicks n points in the order of names (the four field corners for
 * --click, the front patch, back patch and ball for --click-colours), told on the image which
 * comes next; Backspace takes the last click back, Esc cancels. The window has no toolbar (its
 * pixels are the frame's, so a click is a frame pixel). */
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

