/* JPEG frames straight through libjpeg(-turbo): see track_jpeg_decode in track/track_jpeg.h.
 *
 * cv::imdecode goes through the same library with the same settings (accurate integer DCT,
 * "fancy" triangular chroma upsampling) and gives the same pixels, but it costs about a third
 * more per 640 x 480 frame (2.1 against 1.6 ms here: its own buffers and copies around the
 * decoder; drl-track-bench prints both). Here the decoder writes BGR rows into the caller's
 * buffer. */
#include <csetjmp>
#include <cstdio>
#include <string>

#include <jerror.h>
#include <jpeglib.h>

#include "track/track_jpeg.h"

namespace {

/* libjpeg reports errors through error_exit, which must not return: it jumps back to
 * decode_into. Warnings (emit_message level -1) that mean lost picture are kept: data that ends
 * early (the rest of the frame would be grey fill) and damaged entropy-coded data (a marker
 * inside it, a lost restart: blocks of garbage). Others, such as the extraneous bytes before a
 * marker some UVC cameras write, leave the picture whole and pass, as in cv::imdecode. */
struct jpeg_err_t {
    jpeg_error_mgr mgr;
    jmp_buf back;
    char msg[JMSG_LENGTH_MAX];
    const char *lost; /* why the picture is incomplete, or NULL */
};

void on_error(j_common_ptr c)
{
    jpeg_err_t *e = reinterpret_cast<jpeg_err_t *>(c->err);
    (*c->err->format_message)(c, e->msg);
    std::longjmp(e->back, 1);
}

void on_message(j_common_ptr c, int level)
{
    if (level >= 0)
        return; /* trace messages */
    jpeg_err_t *e = reinterpret_cast<jpeg_err_t *>(c->err);
    c->err->num_warnings++;
    if (e->lost)
        return;
    switch (c->err->msg_code) {
    case JWRN_JPEG_EOF:
        e->lost = "JPEG data ends before the image does (truncated frame)";
        break;
    case JWRN_HIT_MARKER:
    case JWRN_MUST_RESYNC:
    case JWRN_NOT_SEQUENTIAL:
        e->lost = "corrupt JPEG data (the entropy-coded segment is damaged)";
        break;
    default:
        break;
    }
}

/* Between setjmp and a longjmp from the library only libjpeg's own C frames run, so no C++
 * destructor is skipped; the Mat is sized (create) after the header, before decoding starts.
 * Returns 0 or -1 with a message in e->msg. */
int decode_into(const unsigned char *data, unsigned long size, jpeg_err_t *e, cv::Mat *bgr)
{
    jpeg_decompress_struct c;
    c.err = jpeg_std_error(&e->mgr);
    e->mgr.error_exit = on_error;
    e->mgr.emit_message = on_message;
    e->msg[0] = '\0';
    e->lost = nullptr;
    if (setjmp(e->back)) {
        jpeg_destroy_decompress(&c);
        return -1;
    }
    jpeg_create_decompress(&c);
    jpeg_mem_src(&c, data, size);
    jpeg_read_header(&c, TRUE);
    if (c.image_width > 8192 || c.image_height > 8192) {
        std::snprintf(e->msg, sizeof e->msg, "%u x %u px is out of range (1..8192)",
                      c.image_width, c.image_height);
        jpeg_destroy_decompress(&c);
        return -1;
    }
    c.out_color_space = JCS_EXT_BGR; /* also from greyscale JPEGs */
    c.dct_method = JDCT_ISLOW;
    c.do_fancy_upsampling = TRUE;
    jpeg_start_decompress(&c);
    /* A Mat over someone else's memory (u == NULL) is not written into: it gets its own. */
    if (!bgr->u)
        bgr->release();
    bgr->create((int)c.output_height, (int)c.output_width, CV_8UC3);
    while (c.output_scanline < c.output_height) {
        JSAMPROW row = bgr->ptr(c.output_scanline);
        jpeg_read_scanlines(&c, &row, 1);
    }
    jpeg_finish_decompress(&c);
    jpeg_destroy_decompress(&c);
    return 0;
}

}  // namespace

int track_jpeg_decode(const void *data, size_t size, cv::Mat *bgr, std::string *why)
{
    if (!bgr || (!data && size))
        return TRACK_ERR_ARG;
    auto fail = [&](const std::string &m) {
        if (why)
            *why = m;
        return (int)TRACK_ERR_MALFORMED;
    };
    if (size < 4)
        return fail("JPEG of " + std::to_string(size) + " bytes: no image");
    const unsigned char *p = static_cast<const unsigned char *>(data);
    if (p[0] != 0xFF || p[1] != 0xD8)
        return fail("not a JPEG (no start-of-image marker)");
    jpeg_err_t e;
    if (decode_into(p, (unsigned long)size, &e, bgr) != 0)
        return fail(std::string("JPEG does not decode: ") + e.msg);
    if (e.lost)
        return fail(e.lost);
    return TRACK_OK;
}
