#include "field_jpeg.h"

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

static std::vector<uint8_t> buf;

extern "C" int field_jpeg_encode(const uint8_t *bgr, int width, int height, size_t stride,
                                 int quality, const uint8_t **out, size_t *len)
{
    try {
        cv::Mat img(height, width, CV_8UC3, const_cast<uint8_t *>(bgr), stride);
        if (!cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, quality}))
            return -1;
    } catch (...) {
        return -1;
    }
    *out = buf.data();
    *len = buf.size();
    return 0;
}
