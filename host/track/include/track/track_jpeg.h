/* drl-track's JPEG decoder: one JPEG frame into a reused BGR buffer (libjpeg-turbo).
 *
 * Contract. Input: the bytes of one JPEG image (Huffman tables may be missing, as UVC cameras
 * send MJPG). Output: *bgr, CV_8UC3 BGR of the image's size. Errors: TRACK_ERR_ARG,
 * TRACK_ERR_MALFORMED (below). */
#ifndef TRACK_TRACK_JPEG_H
#define TRACK_TRACK_JPEG_H

#include <cstddef>
#include <string>

#include <opencv2/core.hpp>

#include "track/track_config.h"

/* A JPEG frame (an MJPG camera's, a drl.image_t's) decoded by libjpeg into *bgr as CV_8UC3 BGR
 * (accurate DCT, interpolated chroma: the same pixels as cv::imdecode, at about three
 * quarters of its cost). *bgr's buffer is reused when it is its own and of the right size, so a caller
 * decoding frame after frame into one Mat allocates once. Returns TRACK_OK, TRACK_ERR_ARG or
 * TRACK_ERR_MALFORMED (not a JPEG, corrupt, truncated, over 8192 px; reason in *why if not
 * NULL), and then *bgr holds no valid frame. */
int track_jpeg_decode(const void *data, size_t size, cv::Mat *bgr, std::string *why);

#endif
