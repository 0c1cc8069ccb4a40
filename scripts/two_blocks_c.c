/* The timing program of scripts/two_blocks_c, after the x2.c that two_blocks_c.py writes:
 * 128 blocks of 8 targets (FK of random joints) transposed into lanes once; each round
 * times, in turn, x2_plain, x2_interleaved and x2_sequential over the 64 pairs of blocks,
 * and paper_arm_ik_many on the same 1024 targets in the single-call layout (the
 * transposition included), and a transposition alone (in, a trivial body, out). Prints
 * the min and median ns per target, and whether the variants equal x2_plain bit for bit. */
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
static double times[5][ROUNDS_MAX];

int main(int argc, char **argv)
{
    int rounds = argc > 1 ? atoi(argv[1]) : 301, r, v, b, l, i;
    const char *names[5] = {"plain", "interleaved", "sequential", "ik_many", "transpose"};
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
    }
    for (v = 1; v < 3; v++) {
        int same = !memcmp(jl[0], jl[v], sizeof jl[0]) && !memcmp(sl[0], sl[v], sizeof sl[0]);
        printf("%s: %s x2_plain's results\n", names[v], same ? "bit for bit" : "DIFFERS FROM");
    }
    for (v = 0; v < 5; v++) {
        qsort(times[v], (size_t)rounds, sizeof(double), cmp);
        printf("%-12s min %6.1f  median %6.1f ns per target\n", names[v], times[v][0], times[v][rounds / 2]);
    }
    return 0;
}
