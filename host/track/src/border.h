/* The field's border in one frame as four fitted lines (internal to drl_track's calibration).
 *
 * track_border_find looks for the four border lines in a line-evidence mask (pixels of thin
 * bright structures: whiteness over its local median, see calibrate.cpp) and returns the field's
 * corners, at the centres of the lines, in image order TL, TR, BR, BL (by u + v and u - v). It
 * needs no closed outline: a line may be broken (shadow, hot spot, robot, a person) or run a
 * few pixels off the image. Candidates come from a Hough vote; every choice of two roughly
 * parallel pairs is scored by how much of its four sides between their intersections the mask
 * covers, and must look like the field (each side at least 40 % covered, long sides about 1.5
 * times the short ones, corners near the image); the best-covered quadrilateral wins, so the
 * centre line (a half field), goal bars, a net or a goal box's lines (short stretches) lose to
 * the border. Each chosen line is refitted by least squares on the mask pixels near it.
 * Returns true with corners set, or false with *found saying what was seen (how many line
 * candidates, the best quadrilateral's cover and shape). */
#ifndef TRACK_BORDER_H
#define TRACK_BORDER_H

#include <string>

#include <opencv2/core.hpp>

bool track_border_find(const cv::Mat &mask, cv::Point2d corners[4], std::string *found);

#endif
