/* The timing program of scripts/two_blocks_c, after the x2.c that two_blocks_c.py writes:
 * 128 blocks of 8 targets (FK of random joints) transposed into lanes once; each round
 * times, in turn, x2_plain, x2_interleaved and x2_sequential over the 64 pairs of blocks,
 * and paper_arm_ik_many on the same 1024 targets in the single-call layout (the
 * transposition included), a transposition alone (in, a trivial body, out: the header's
 * shuffles) and the same with the input side by masked broadcast loads (`bcast`: each
 * pair of half rows by one `vbroadcastf64x4` under a mask, then 16 shuffles instead of
 * 24). Prints the min and median ns per target, and whether the variants equal x2_plain
 * (and the two transpositions each other) bit for bit. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define TL PAPER_ARM_TARGET_LEN
#define JL PAPER_ARM_JOINTS_LEN
#ifndef NB
#define NB 128 /* blocks of 8 targets: -DNB=16 for 128 targets */
#endif
typedef PAPER_ARM8_v V;
typedef PAPER_ARM8_m M;
typedef void pair_fn(const V *, V *, M *, const V *, V *, M *);
static V tl[NB][TL], jl[3][NB][JL];
static M sl[3][NB][2];
static double aos_t[NB * 8][TL], aos_j[NB * 8][JL];
static uint32_t aos_s[NB * 8][2];

__attribute__((noinline)) PAPER_ARM_TARGET_V4 static void transpose_only(const double *targets, double *joints)
{
    size_t l, e;
    V target_l[TL], joints_l[JL], r[8];
    for (e = 0; e + 8 <= TL; e += 8) {
        for (l = 0; l < 8; ++l) r[l] = (V)*(const PAPER_ARM8_u *)(targets + l * TL + e);
        PAPER_ARM8_transpose(target_l + e, r);
    }
    for (e = 0; e < JL; e++) joints_l[e] = target_l[e] + target_l[e + TL - JL];
    for (e = 0; e + 8 <= JL; e += 8) {
        PAPER_ARM8_transpose(r, joints_l + e);
        for (l = 0; l < 8; ++l) *(PAPER_ARM8_u *)(joints + l * JL + e) = r[l];
    }
}

#include <immintrin.h>
/* The input transposition by masked broadcasts: 8 rows `stride` apart, 8 columns. */
static inline __attribute__((always_inline)) PAPER_ARM_TARGET_V4 void load_t8_bcast(V *o, const double *rows, size_t stride)
{
    __m512d a[8];
    int i;
    for (i = 0; i < 4; i++) {
        a[i] = _mm512_mask_broadcast_f64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(rows + i * stride)), 0xF0, _mm256_loadu_pd(rows + (i + 4) * stride));
        a[i + 4] = _mm512_mask_broadcast_f64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(rows + i * stride + 4)), 0xF0, _mm256_loadu_pd(rows + (i + 4) * stride + 4));
    }
    /* a[i] = [r_i[0..4] | r_{i+4}[0..4]], a[i+4] = [r_i[4..8] | r_{i+4}[4..8]]: a 4x4
       transposition inside each 256-bit half of a[0..4] gives columns 0..3, of a[4..8]
       columns 4..7. */
    const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    const __m512i hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    for (i = 0; i < 8; i += 4) {
        __m512d t0 = _mm512_unpacklo_pd(a[i], a[i + 1]), t1 = _mm512_unpackhi_pd(a[i], a[i + 1]);
        __m512d t2 = _mm512_unpacklo_pd(a[i + 2], a[i + 3]), t3 = _mm512_unpackhi_pd(a[i + 2], a[i + 3]);
        o[i + 0] = (V)_mm512_permutex2var_pd(t0, lo, t2);
        o[i + 1] = (V)_mm512_permutex2var_pd(t1, lo, t3);
        o[i + 2] = (V)_mm512_permutex2var_pd(t0, hi, t2);
        o[i + 3] = (V)_mm512_permutex2var_pd(t1, hi, t3);
    }
}
__attribute__((noinline)) PAPER_ARM_TARGET_V4 static void transpose_bcast(const double *targets, double *joints)
{
    size_t l, e;
    V target_l[TL], joints_l[JL], r[8];
    for (e = 0; e + 8 <= TL; e += 8) load_t8_bcast(target_l + e, targets + e, TL);
    for (e = 0; e < JL; e++) joints_l[e] = target_l[e] + target_l[e + TL - JL];
    for (e = 0; e + 8 <= JL; e += 8) {
        PAPER_ARM8_transpose(r, joints_l + e);
        for (l = 0; l < 8; ++l) *(PAPER_ARM8_u *)(joints + l * JL + e) = r[l];
    }
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#define ROUNDS_MAX 2000
static double times[6][ROUNDS_MAX];

int main(int argc, char **argv)
{
    int rounds = argc > 1 ? atoi(argv[1]) : 301, r, v, b, l, i;
    const char *names[6] = {"plain", "interleaved", "sequential", "ik_many", "transpose", "bcast"};
    pair_fn *fs[3] = {x2_plain, x2_interleaved, x2_sequential};
    if (rounds < 1 || rounds > ROUNDS_MAX) return 64;
    srand(7);
    for (b = 0; b < NB; b++) {
        for (l = 0; l < 8; l++) {
            double q[PAPER_ARM_FK_JOINTS_LEN], t[TL];
            for (i = 0; i < PAPER_ARM_FK_JOINTS_LEN; i++) q[i] = (rand() / (double)RAND_MAX - 0.5) * 2.0;
            paper_arm_fk(q, t);
            for (i = 0; i < TL; i++) tl[b][i][l] = aos_t[b * 8 + l][i] = t[i];
        }
    }
    for (r = 0; r < rounds; r++) {
        double t0;
        for (v = 0; v < 3; v++) {
            t0 = now();
            for (b = 0; b < NB; b += 2) fs[v](tl[b], jl[v][b], sl[v][b], tl[b + 1], jl[v][b + 1], sl[v][b + 1]);
            times[v][r] = (now() - t0) * 1e9 / (NB * 8);
        }
        t0 = now();
        paper_arm_ik_many(NB * 8, &aos_t[0][0], &aos_j[0][0], &aos_s[0][0]);
        times[3][r] = (now() - t0) * 1e9 / (NB * 8);
        t0 = now();
        for (b = 0; b < NB; b++) transpose_only(&aos_t[b * 8][0], &aos_j[b * 8][0]);
        times[4][r] = (now() - t0) * 1e9 / (NB * 8);
        t0 = now();
        for (b = 0; b < NB; b++) transpose_bcast(&aos_t[b * 8][0], &aos_j[b * 8][0]);
        times[5][r] = (now() - t0) * 1e9 / (NB * 8);
    }
    {
        static double ref[NB * 8][JL];
        for (b = 0; b < NB; b++) transpose_only(&aos_t[b * 8][0], &ref[b * 8][0]);
        for (b = 0; b < NB; b++) transpose_bcast(&aos_t[b * 8][0], &aos_j[b * 8][0]);
        printf("bcast transposition %s\n", memcmp(ref, aos_j, sizeof ref) ? "DIFFERS" : "equal");
    }
    for (v = 1; v < 3; v++) {
        int same = !memcmp(jl[0], jl[v], sizeof jl[0]) && !memcmp(sl[0], sl[v], sizeof sl[0]);
        printf("%s: %s x2_plain's results\n", names[v], same ? "bit for bit" : "DIFFERS FROM");
    }
    for (v = 0; v < 6; v++) {
        qsort(times[v], (size_t)rounds, sizeof(double), cmp);
        printf("%-12s min %6.1f  median %6.1f ns per target\n", names[v], times[v][0], times[v][rounds / 2]);
    }
    return 0;
}
