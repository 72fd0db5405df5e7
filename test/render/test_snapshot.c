/* Off-screen snapshots (core/render/snapshot.h): the nominal stance with COM, ZMP,
 * a foot path and all four feet down renders to a PNG of the right size that
 * is not blank, shows the robot's link colours, the support polygon and the
 * markers, and is the same pixel for pixel when rendered twice; a robot
 * walked 2 m away is still in view (the camera follows the body); bad scenes
 * are refused with RSP_EINVAL and write nothing; an unwritable path gives
 * RSP_EIO; no temporary file is ever left behind. */
#include "snapshot.h"

#include "rsp_test.h"
#include "support/default_model.h"

#include <dirent.h>
#include <png.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* LeakSanitizer (make test-asan): Mesa's OSMesa keeps a few hundred bytes
 * it allocates in OSMesaMakeCurrent (the framebuffer object, about 184 bytes
 * per context, plus ~300 bytes once per process) after OSMesaDestroyContext.
 * Measured with rsp_snapshot under ASan: the amount does not grow with the
 * number of frames, only by that much per renderer created. Nothing to free
 * from our side, so leaks whose stack lies in libOSMesa are suppressed for
 * this test only; our own buffers and libpng's are still checked. The hook
 * is LSan's documented default-suppressions callback (a plain function in
 * other builds). */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libOSMesa.so\n"; }
const char *__lsan_default_options(void);
const char *__lsan_default_options(void) { return "print_suppressions=0"; }

typedef struct image {
    int w, h;
    unsigned char *rgb; /* top row first */
    int was_rgb8;       /* the file itself is 8-bit RGB (no alpha, no palette) */
} image_t;

static int read_png(const char *path, image_t *im)
{
    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    memset(im, 0, sizeof *im);
    if (!png_image_begin_read_from_file(&pi, path)) {
        fprintf(stderr, "%s: %s\n", path, pi.message);
        return -1;
    }
    im->was_rgb8 = pi.format == PNG_FORMAT_RGB;
    pi.format = PNG_FORMAT_RGB;
    im->w = (int)pi.width;
    im->h = (int)pi.height;
    im->rgb = malloc(PNG_IMAGE_SIZE(pi));
    if (!im->rgb || !png_image_finish_read(&pi, NULL, im->rgb, 0, NULL)) {
        fprintf(stderr, "%s: %s\n", path, pi.message);
        png_image_free(&pi);
        free(im->rgb);
        im->rgb = NULL;
        return -1;
    }
    return 0;
}

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static int count_tmp_files(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    if (!d)
        return -1;
    for (struct dirent *e; (e = readdir(d));)
        if (strstr(e->d_name, ".tmp"))
            n++;
    closedir(d);
    return n;
}

static long distinct_colours(const image_t *im)
{
    uint8_t *seen = calloc(1u << 21, 1); /* 2^24 bits */
    long n = 0;
    if (!seen)
        return -1;
    for (long i = 0; i < (long)im->w * im->h; i++) {
        const unsigned char *p = im->rgb + 3 * i;
        const uint32_t v = (uint32_t)p[0] << 16 | (uint32_t)p[1] << 8 | p[2];
        if (!(seen[v >> 3] & (1u << (v & 7)))) {
            seen[v >> 3] |= (uint8_t)(1u << (v & 7));
            n++;
        }
    }
    free(seen);
    return n;
}

/* Pixel classes by hue. Lighting has no specular term, so a lit surface is
 * its base colour times a brightness and keeps its channel ratios. */
enum { PX_RED_LINK, PX_BLUE_LINK, PX_GREEN_LINK, PX_SUPPORT, PX_COM, PX_ZMP, PX_CLASSES };
static const char *PX_NAME[PX_CLASSES] = {"red link 4", "blue link 2", "green link 6",
                                          "support polygon", "COM magenta", "ZMP cyan"};

static int px_class(const unsigned char *p, int cls)
{
    const int r = p[0], g = p[1], b = p[2];
    switch (cls) {
    case PX_RED_LINK: return r > 60 && r > 3 * g && r > 3 * b;          /* (0.86, 0.18, 0.14) */
    case PX_BLUE_LINK: return b > 60 && b > 3 * r && 10 * b > 17 * g;   /* (0.18, 0.36, 0.86) */
    case PX_GREEN_LINK: return g > 60 && g > 3 * r && g > 2 * b;        /* (0.16, 0.66, 0.24) */
    /* translucent yellow over the ground, about (227, 206, 107) */
    case PX_SUPPORT: return r > 195 && g > 170 && b < 150 && r - b > 70 && r - g < 45;
    case PX_COM: return r > 120 && b > 110 && g * 3 < r && g * 3 < b;  /* (0.86, 0.10, 0.80) */
    case PX_ZMP: return b > 150 && g > 120 && r < 60;                  /* (0.00, 0.72, 0.86) */
    default: return 0;
    }
}

static void count_classes(const image_t *im, long n[PX_CLASSES])
{
    for (int c = 0; c < PX_CLASSES; c++)
        n[c] = 0;
    for (long i = 0; i < (long)im->w * im->h; i++)
        for (int c = 0; c < PX_CLASSES; c++)
            n[c] += px_class(im->rgb + 3 * i, c);
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_snapshot");
    rsp_err_t err;
    char dir[] = "/tmp/test_snapshot.XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char a_png[256], b_png[256], c_png[256], d_png[256], e_png[256], bad_png[256];
    snprintf(a_png, sizeof a_png, "%s/a.png", dir);
    snprintf(b_png, sizeof b_png, "%s/b.png", dir);
    snprintf(c_png, sizeof c_png, "%s/c.png", dir);
    snprintf(d_png, sizeof d_png, "%s/d.png", dir);
    snprintf(e_png, sizeof e_png, "%s/e.png", dir);
    snprintf(bad_png, sizeof bad_png, "%s/no/such/dir/x.png", dir);

    /* Sizes outside 64..4096 are refused. */
    rsp_snapshot_t *s = NULL;
    CHECK_EQ_INT(rsp_snapshot_create(m, 63, 480, &s, &err), RSP_EINVAL);
    CHECK(s == NULL && err.message[0] != '\0');
    CHECK_EQ_INT(rsp_snapshot_create(m, 640, 4097, &s, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_snapshot_create(NULL, 640, 480, &s, &err), RSP_EINVAL);

    const int W = 640, H = 480;
    CHECK_EQ_INT(rsp_snapshot_create(m, W, H, &s, &err), 0);
    if (!s) {
        fprintf(stderr, "rsp_snapshot_create: %s\n", err.message);
        rsp_model_destroy(m);
        return rsp_test_finish("test_snapshot");
    }
    CHECK_EQ_INT(rsp_snapshot_width(s), W);
    CHECK_EQ_INT(rsp_snapshot_height(s), H);

    /* The nominal stance, soles on the ground, all four feet down. */
    rsp_snapshot_scene_t sc;
    memset(&sc, 0, sizeof sc);
    rsp_model_nominal_config(m, &sc.config);
    sc.config.base_pos[2] = 0.75;
    sc.stance_mask = 0xF;
    rsp_data_t *data = NULL;
    CHECK_EQ_INT(rsp_data_create(m, &data, &err), 0);
    CHECK_EQ_INT(rsp_model_com(m, data, &sc.config, sc.com), 0);
    sc.has_com = 1;
    sc.has_zmp = 1;
    sc.zmp[0] = sc.com[0] + 0.10; /* off the COM (and the FL leg) so both markers show */
    sc.zmp[1] = sc.com[1] - 0.15;
    /* A planned FR foot path: up 0.1 m, forward 0.15 m, down. */
    double path[31][3];
    for (int i = 0; i < 31; i++) {
        const double u = i / 30.0;
        path[i][0] = 0.60 + 0.15 * u;
        path[i][1] = -0.50;
        path[i][2] = 0.10 * sin(M_PI * u);
    }
    sc.path = (const double (*)[3])path;
    sc.n_path = 31;
    sc.caption = "nominal stance N1 - test_snapshot";

    CHECK_EQ_INT(rsp_snapshot_render(s, &sc, a_png, &err), 0);
    if (err.code)
        fprintf(stderr, "render: %s\n", err.message);
    image_t a = {0}, b = {0};
    CHECK_EQ_INT(read_png(a_png, &a), 0);
    CHECK_EQ_INT(a.w, W);
    CHECK_EQ_INT(a.h, H);
    CHECK(a.was_rgb8);
    if (a.rgb) {
        const long nc = distinct_colours(&a);
        printf("distinct colours: %ld\n", nc);
        CHECK_MSG(nc > 1000, "only %ld distinct colours", nc);
        long n[PX_CLASSES];
        count_classes(&a, n);
        /* Each class is at least a few hundred pixels of 307200. */
        static const long need[PX_CLASSES] = {400, 400, 400, 3000, 30, 30};
        for (int c = 0; c < PX_CLASSES; c++) {
            printf("%-16s %6ld px\n", PX_NAME[c], n[c]);
            CHECK_MSG(n[c] >= need[c], "%s: %ld pixels, need %ld", PX_NAME[c], n[c], need[c]);
        }
        /* Not black, not blown out: the mean is mid-grey-ish. */
        double mean = 0.0;
        for (long i = 0; i < 3L * W * H; i++)
            mean += a.rgb[i];
        mean /= 3.0 * W * H;
        CHECK_MSG(mean > 80.0 && mean < 245.0, "mean %.1f", mean);
        /* The caption: dark glyph pixels on the light banner at the top left. */
        long dark = 0;
        for (int y = 0; y < 20; y++)
            for (int x = 0; x < 300; x++)
                dark += a.rgb[3 * (y * W + x)] == 20 && a.rgb[3 * (y * W + x) + 1] == 20;
        CHECK_MSG(dark > 200, "caption: %ld glyph pixels", dark);
    }

    /* Deterministic: the same scene again gives the same pixels. */
    CHECK_EQ_INT(rsp_snapshot_render(s, &sc, b_png, &err), 0);
    CHECK_EQ_INT(read_png(b_png, &b), 0);
    if (a.rgb && b.rgb && a.w == b.w && a.h == b.h) {
        long diff = 0;
        for (long i = 0; i < 3L * a.w * a.h; i++)
            diff += a.rgb[i] != b.rgb[i];
        CHECK_MSG(diff == 0, "%ld bytes differ between two renders", diff);
    }

    /* Walked 2 m forward and 1 m left (path, COM and ZMP with it): the camera
     * follows, so the robot and its polygon are as visible as before. */
    rsp_snapshot_scene_t moved = sc;
    moved.config.base_pos[0] += 2.0;
    moved.config.base_pos[1] += 1.0;
    moved.com[0] += 2.0;
    moved.com[1] += 1.0;
    moved.zmp[0] += 2.0;
    moved.zmp[1] += 1.0;
    double mpath[31][3];
    for (int i = 0; i < 31; i++) {
        mpath[i][0] = path[i][0] + 2.0;
        mpath[i][1] = path[i][1] + 1.0;
        mpath[i][2] = path[i][2];
    }
    moved.path = (const double (*)[3])mpath;
    moved.caption = NULL;
    CHECK_EQ_INT(rsp_snapshot_render(s, &moved, e_png, &err), 0);
    image_t e = {0};
    CHECK_EQ_INT(read_png(e_png, &e), 0);
    if (e.rgb && a.rgb) {
        long na[PX_CLASSES], ne[PX_CLASSES];
        count_classes(&a, na);
        count_classes(&e, ne);
        for (int c = 0; c < PX_CLASSES; c++)
            CHECK_MSG(ne[c] > na[c] / 2, "moved robot: %s %ld px (at the origin %ld)", PX_NAME[c],
                      ne[c], na[c]);
    }

    /* A bad scene: refused before anything is written. */
    rsp_snapshot_scene_t bad = sc;
    bad.config.q[10] = NAN;
    rsp_err_clear(&err);
    CHECK_EQ_INT(rsp_snapshot_render(s, &bad, c_png, &err), RSP_EINVAL);
    CHECK_EQ_INT(err.code, RSP_EINVAL);
    CHECK_MSG(strstr(err.message, "q[10]") != NULL, "message: '%s'", err.message);
    printf("NaN joint: %s\n", err.message);
    CHECK(!file_exists(c_png));
    bad = sc;
    bad.has_zmp = 1;
    bad.zmp[1] = INFINITY;
    CHECK_EQ_INT(rsp_snapshot_render(s, &bad, c_png, &err), RSP_EINVAL);
    bad = sc;
    bad.config.base_R[0] = 2.0; /* not a rotation */
    CHECK_EQ_INT(rsp_snapshot_render(s, &bad, c_png, &err), RSP_EINVAL);
    bad = sc;
    bad.n_path = 3;
    bad.path = NULL;
    CHECK_EQ_INT(rsp_snapshot_render(s, &bad, c_png, &err), RSP_EINVAL);
    bad = sc;
    bad.stance_mask = 0x10;
    CHECK_EQ_INT(rsp_snapshot_render(s, &bad, c_png, &err), RSP_EINVAL);
    double nan_path[2][3] = {{0, 0, 0}, {0, NAN, 0}};
    bad = sc;
    bad.path = (const double (*)[3])nan_path;
    bad.n_path = 2;
    CHECK_EQ_INT(rsp_snapshot_render(s, &bad, c_png, &err), RSP_EINVAL);
    /* obstacle boxes: a size of 0 or a missing array is refused */
    const double bc[1][3] = {{0.5, 0.0, 0.1}}, bh0[1][3] = {{0.05, 0.0, 0.05}};
    bad = sc;
    bad.n_boxes = 1;
    bad.box_center = bc;
    bad.box_half = bh0;
    CHECK_EQ_INT(rsp_snapshot_render(s, &bad, c_png, &err), RSP_EINVAL);
    CHECK(strstr(err.message, "box") != NULL);
    bad.box_half = NULL;
    CHECK_EQ_INT(rsp_snapshot_render(s, &bad, c_png, &err), RSP_EINVAL);
    CHECK(!file_exists(c_png));
    CHECK_EQ_INT(rsp_snapshot_render(s, &sc, "", &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_snapshot_render(s, NULL, c_png, &err), RSP_EINVAL);

    /* An unwritable path. */
    rsp_err_clear(&err);
    CHECK_EQ_INT(rsp_snapshot_render(s, &sc, bad_png, &err), RSP_EIO);
    CHECK(err.message[0] != '\0');
    printf("unwritable: %s\n", err.message);
    /* A directory in the way of the final name: the rename fails after the
     * temporary file was written, which must be removed. */
    CHECK_EQ_INT(mkdir(d_png, 0755), 0);
    char inside[300];
    snprintf(inside, sizeof inside, "%s/keep", d_png);
    FILE *keep = fopen(inside, "w");
    CHECK(keep != NULL);
    if (keep)
        fclose(keep);
    CHECK_EQ_INT(rsp_snapshot_render(s, &sc, d_png, &err), RSP_EIO);
    printf("rename onto a directory: %s\n", err.message);

    /* After all of that: no temporary file anywhere. */
    CHECK_EQ_INT(count_tmp_files(dir), 0);

    /* The renderer keeps working after the failures. */
    CHECK_EQ_INT(rsp_snapshot_render(s, &sc, c_png, &err), 0);
    CHECK(file_exists(c_png));

    free(a.rgb);
    free(b.rgb);
    free(e.rgb);
    rsp_snapshot_destroy(s);
    rsp_snapshot_destroy(NULL);
    rsp_data_destroy(data);
    rsp_model_destroy(m);
    /* Clean up the temp dir. */
    const char *files[] = {a_png, b_png, c_png, e_png, inside};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        unlink(files[i]);
    rmdir(d_png);
    CHECK_EQ_INT(rmdir(dir), 0);
    return rsp_test_finish("test_snapshot");
}
