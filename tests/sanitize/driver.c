/* Sanitizer driver for an hmd-emitted C header (prefix `k`, either axes mode): calls the
 * kernels on random, NaN, infinite, huge and reachable targets, each buffer a separate
 * heap block of exactly the documented length (so AddressSanitizer sees any access
 * beyond it), and checks that a branch reported valid has finite joints.
 *
 *   cc -std=c99 -g -O1 -fsanitize=address,undefined,float-cast-overflow \
 *      -fno-sanitize-recover=all -I DIR driver.c -o driver -lm && ./driver CASES SEED
 * Prints "cases N valid V" and exits 0; any sanitizer report or failed check exits non-zero. */
#define K_IMPLEMENTATION
#include "k.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned long long rng = 88172645463325252ull;
static double uniform(void) { /* xorshift64, in [-1, 1) */
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

static double *block(size_t n) {
    double *p = malloc(n * sizeof(double));
    if (!p) { perror("malloc"); exit(2); }
    return p;
}

/* The paper arm (Fig. 1, u2's moment corrected), direction then moment per joint. */
#ifdef K_AXES_LEN
static const double PAPER_AXES[18] = {
    1, 0, 0, 0, 0, 1,
    0.7071067811865476, 0, 0.7071067811865476, 0.35355339059327373, 0, -0.35355339059327373,
    -0.7071067811865476, -0.7071067811865476, 0, 1, -1, 0,
};
#endif

static double special(int kind) {
    switch (kind) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return 1e300 * uniform();
    case 4: return 1e-310 * uniform();
    default: return -0.0;
    }
}

int main(int argc, char **argv) {
    long cases = argc > 1 ? atol(argv[1]) : 1000;
    if (argc > 2) rng ^= (unsigned long long)atoll(argv[2]) * 0x9E3779B97F4A7C15ull;
#ifdef K_AXES_LEN
    double *axes = block(K_AXES_LEN);
    uint32_t *flags = malloc(K_AXES_FLAGS_LEN * sizeof(uint32_t));
#define AXES axes,
#else
#define AXES
#endif
    double *target = block(K_TARGET_LEN);
    double *joints = block(K_JOINTS_LEN);
    double *fk_joints = block(K_FK_JOINTS_LEN);
    double *error = block(K_ERROR_LEN);
    uint32_t *status = malloc(K_STATUS_LEN * sizeof(uint32_t));
    long valid = 0, nonfinite_valid = 0;
    for (long c = 0; c < cases; c++) {
        int kind = (int)(c % 6);
#ifdef K_AXES_LEN
        memcpy(axes, PAPER_AXES, sizeof PAPER_AXES);
        if (c % 7 == 6) { /* garbage axes now and then: the kernels must not misbehave */
            for (int i = 0; i < K_AXES_LEN; i++) axes[i] = c % 14 == 6 ? special(i % 6) : uniform();
        }
        k_check_axes(axes, flags);
#endif
        /* A reachable target from random joints, then spoilt according to `kind`. */
        for (int i = 0; i < K_FK_JOINTS_LEN; i++) fk_joints[i] = uniform() * (i % K_K == 0 ? 3.0 : 1.0);
        k_fk(AXES fk_joints, target);
        switch (kind) {
        case 0: break;                                              /* reachable */
        case 1: for (int i = 0; i < K_TARGET_LEN; i++) target[i] = uniform(); break; /* random */
        case 2: target[(size_t)(c / 6) % K_TARGET_LEN] = NAN; break;
        case 3: target[(size_t)(c / 6) % K_TARGET_LEN] = (c & 1) ? INFINITY : -INFINITY; break;
        case 4: for (int i = 0; i < K_TARGET_LEN; i++) target[i] *= 1e300; break; /* huge */
        default: for (int i = 0; i < K_TARGET_LEN; i++) target[i] = special((int)((c + i) % 6)); break;
        }
        k_ik(AXES target, joints, status);
        k_ik_error(AXES target, error);
        {
            /* The batch (SIMD lanes) on m = 1..9 copies in exact-size blocks: every lane
             * width's block transposition and tail under the sanitizers; the status words
             * equal the single call's. */
            size_t m = 1 + (size_t)(c % 9), i;
            double *ts = malloc(m * K_TARGET_LEN * sizeof(double));
            double *js = malloc(m * K_JOINTS_LEN * sizeof(double));
            uint32_t *ss = malloc(m * K_STATUS_LEN * sizeof(uint32_t));
            for (i = 0; i < m; i++) memcpy(ts + i * K_TARGET_LEN, target, K_TARGET_LEN * sizeof(double));
            k_ik_many(m, AXES ts, js, ss);
            for (i = 0; i < m * K_STATUS_LEN; i++) {
                if (ss[i] != status[i % K_STATUS_LEN]) {
                    fprintf(stderr, "case %ld: batch item %zu status %u, single call %u\n", c,
                            i / K_STATUS_LEN, ss[i], status[i % K_STATUS_LEN]);
                    return 1;
                }
            }
            free(ts); free(js); free(ss);
        }
        for (int b = 0; b < K_STATUS_LEN; b++) {
            if (status[b] == K_VALID) {
                valid++;
                for (int i = 0; i < K_JOINTS_LEN / 2; i++) {
                    if (!isfinite(joints[b * (K_JOINTS_LEN / 2) + i])) {
                        fprintf(stderr, "case %ld: branch %d valid with a non-finite joint\n", c, b);
                        return 1;
                    }
                }
                if (kind == 2 || kind == 3) {
                    if (!nonfinite_valid)
                        fprintf(stderr, "case %ld: branch %d valid for a target with a non-finite entry %ld\n",
                                c, b, (c / 6) % K_TARGET_LEN);
                    nonfinite_valid++;
                }
            }
        }
    }
    printf("cases %ld valid %ld nonfinite_valid %ld\n", cases, valid, nonfinite_valid);
    free(target); free(joints); free(fk_joints); free(error); free(status);
#ifdef K_AXES_LEN
    free(axes); free(flags);
#endif
    return 0;
}
