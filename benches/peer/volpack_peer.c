/* Renders a u8 volume with VolPack (Lacroute & Levoy's shear-warp,
 * Debian's libvolpack1-dev): classified once per transfer function into
 * run-length encoded copies, then per frame composited at volume resolution
 * and warped once. One thread, unshaded emission-absorption, a parallel
 * projection whose matrices the driver (volpack_peer.py) computes from
 * hisplat's camera.
 *
 * usage: volpack_peer RAW NX NY NZ SIZE REPEAT OUT.ppm MODEL VIEW WINDOW < TF
 *   MODEL, VIEW: 16 comma-separated numbers, row-major 4x4 matrices
 *   (object -> world, world -> eye); WINDOW: "half_width,half_height,depth";
 *   TF: 256 lines on stdin "r g b opacity" (opacity per voxel).
 * Prints: classify_ms=<t> render_ms=<median> (times of REPEAT frames).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <volpack.h>

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

static void check(vpContext *vpc, vpResult r, const char *what) {
    if (r != VP_OK) {
        fprintf(stderr, "volpack: %s: %s\n", what, vpGetErrorString(vpGetError(vpc)));
        exit(2);
    }
}

static void matrix(const char *s, vpMatrix4 m) {
    for (int i = 0; i < 16; i++) {
        m[i / 4][i % 4] = strtod(s, (char **)&s);
        if (*s == ',') s++;
    }
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc != 11) {
        fprintf(stderr, "usage: %s RAW NX NY NZ SIZE REPEAT OUT.ppm MODEL VIEW WINDOW < TF\n", argv[0]);
        return 2;
    }
    int nx = atoi(argv[2]), ny = atoi(argv[3]), nz = atoi(argv[4]);
    int size = atoi(argv[5]), repeat = atoi(argv[6]);
    size_t n = (size_t)nx * ny * nz;
    unsigned char *vox = malloc(n);
    FILE *f = fopen(argv[1], "rb");
    if (!f || fread(vox, 1, n, f) != n) {
        fprintf(stderr, "cannot read %zu bytes from %s\n", n, argv[1]);
        return 2;
    }
    fclose(f);
    static float opacity[256], colour[256 * 3];
    for (int i = 0; i < 256; i++) {
        if (scanf("%f %f %f %f", &colour[3 * i], &colour[3 * i + 1], &colour[3 * i + 2],
                  &opacity[i]) != 4) {
            fprintf(stderr, "the transfer function needs 256 lines\n");
            return 2;
        }
    }
    /* VolPack's lookup shader indexes its colour table with a 2-byte
     * field: a voxel is that index and the density (its classification
     * parameter), padded to 4 bytes. */
    typedef struct {
        unsigned short colour;
        unsigned char density, pad;
    } Voxel;
    Voxel *voxels = malloc(n * sizeof(Voxel));
    for (size_t i = 0; i < n; i++) {
        voxels[i].colour = vox[i];
        voxels[i].density = vox[i];
        voxels[i].pad = 0;
    }
    vpContext *vpc = vpCreateContext();
    check(vpc, vpSetVolumeSize(vpc, nx, ny, nz), "volume size");
    check(vpc, vpSetVoxelSize(vpc, sizeof(Voxel), 2, 1, 1), "voxel size");
    check(vpc, vpSetVoxelField(vpc, 0, 2, 0, 255), "colour field");
    check(vpc, vpSetVoxelField(vpc, 1, 1, 2, 255), "density field");
    check(vpc,
          vpSetRawVoxels(vpc, voxels, (int)(n * sizeof(Voxel)), sizeof(Voxel),
                         nx * sizeof(Voxel), nx * ny * sizeof(Voxel)),
          "raw voxels");
    check(vpc, vpSetClassifierTable(vpc, 0, 1, opacity, sizeof(opacity)), "classifier");
    check(vpc, vpSetLookupShader(vpc, 3, 1, 0, colour, sizeof(colour), 0, NULL, 0), "shader");
    check(vpc, vpSetd(vpc, VP_MIN_VOXEL_OPACITY, 1e-4), "min opacity");
    /* hisplat's early termination at 2^-15, VTK's saturation point. */
    check(vpc, vpSetd(vpc, VP_MAX_RAY_OPACITY, 1.0 - 3.1e-5), "max ray opacity");
    double t0 = now_ms();
    check(vpc, vpClassifyVolume(vpc), "classify");
    double classify = now_ms() - t0;

    vpMatrix4 model, view;
    matrix(argv[8], model);
    matrix(argv[9], view);
    double hw, hh, depth;
    if (sscanf(argv[10], "%lf,%lf,%lf", &hw, &hh, &depth) != 3) {
        fprintf(stderr, "bad window %s\n", argv[10]);
        return 2;
    }
    check(vpc, vpCurrentMatrix(vpc, VP_MODEL), "model");
    check(vpc, vpSetMatrix(vpc, model), "model matrix");
    check(vpc, vpCurrentMatrix(vpc, VP_VIEW), "view");
    check(vpc, vpSetMatrix(vpc, view), "view matrix");
    check(vpc, vpCurrentMatrix(vpc, VP_PROJECT), "project");
    check(vpc, vpIdentityMatrix(vpc), "identity");
    check(vpc, vpWindow(vpc, VP_PARALLEL, -hw, hw, -hh, hh, -depth, depth), "window");
    unsigned char *image = malloc((size_t)size * size * 3);
    check(vpc, vpSetImage(vpc, image, size, size, size * 3, VP_RGB), "image");
    double *times = malloc(sizeof(double) * (repeat + 1));
    check(vpc, vpRenderClassifiedVolume(vpc), "warm-up render");
    for (int r = 0; r < repeat; r++) {
        double t = now_ms();
        check(vpc, vpRenderClassifiedVolume(vpc), "render");
        times[r] = now_ms() - t;
    }
    qsort(times, repeat, sizeof(double), cmp);
    FILE *o = fopen(argv[7], "wb");
    if (!o) {
        fprintf(stderr, "cannot write %s\n", argv[7]);
        return 2;
    }
    fprintf(o, "P6\n%d %d\n255\n", size, size);
    /* VolPack's row 0 is the bottom of the image. */
    for (int y = size - 1; y >= 0; y--) fwrite(image + (size_t)y * size * 3, 1, size * 3, o);
    fclose(o);
    printf("classify_ms=%.3f render_ms=%.3f\n", classify, times[repeat / 2]);
    vpDestroyContext(vpc);
    return 0;
}
