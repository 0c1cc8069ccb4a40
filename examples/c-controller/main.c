/*
 * A fixed-rate control loop over a sampled hyper-state trajectory, using the
 * straight-line IK kernel emitted by hmd (paper_arm.h, prefix `arm`, order >= 1).
 *
 * Every tick (1 kHz here) the loop receives the target hyper-state of the tool:
 * pose, velocity, acceleration, ... as an HMD tensor. In this demo the sampled
 * trajectory is synthesized with arm_fk from a smooth joint motion (a planner would
 * provide it in a real controller). arm_ik returns both branches; the loop follows the
 * valid branch nearest to the measured joint positions (here: the motion itself, as an
 * encoder would report it) and prints the joint rates (alpha' in rad/s, d' in length
 * units/s) that a velocity-controlled drive would get.
 *
 * Output, one line per tick: tick t branch status alpha1' d1' alpha2' d2' alpha3' d3'
 * (branch -1 and nan rates when neither branch is valid).
 *
 * The buffers have the header's element type ARM_SCALAR: double, or float for a header
 * emitted with `--scalar float` (`make float`: -Os, single precision, as on a
 * Cortex-M4F); the trajectory is synthesized in double and rounded once.
 */
#include <stdio.h>
#include <math.h>
/* This file is the one translation unit that defines the kernels (single-header library). */
#define ARM_IMPLEMENTATION
#include "paper_arm.h"

#define TICKS 50
#define TWO_PI 6.283185307179586
#define RATE_HZ 1000.0

typedef ARM_SCALAR real;

/* Taylor coefficients c[0..K) of a0 + a1 sin(w t) at time t (c[k] = k-th derivative / k!). */
static void sine_series(double a0, double a1, double w, double t, real *c)
{
    double f = 1.0;
    int k;
    for (k = 0; k < ARM_K; k++) {
        /* k-th derivative of sin(w t) is w^k sin(w t + k pi / 2). */
        double d = a1 * pow(w, (double)k) * sin(w * t + k * 1.5707963267948966);
        if (k > 0) f *= (double)k;
        c[k] = (real)((k == 0 ? a0 : 0.0) + d / f);
    }
}

/* Squared distance of branch b's joint positions to the measured ones (angles mod 2 pi). */
static double distance(const real *joints, int b, const real *measured)
{
    double s = 0.0;
    int j;
    for (j = 0; j < 3; j++) {
        const real *h = &joints[ARM_IK_JOINT_AT(b, j, 0, 0)];
        const real *m = &measured[ARM_FK_JOINT_AT(j, 0, 0)];
        const double da = remainder((double)h[0] - (double)m[0], TWO_PI);
        const double dd = (double)h[ARM_K] - (double)m[ARM_K];
        s += da * da + dd * dd;
    }
    return s;
}

int main(void)
{
    static real motion[ARM_FK_JOINTS_LEN], target[ARM_TARGET_LEN], joints[ARM_JOINTS_LEN];
    uint32_t status[ARM_STATUS_LEN];
    int tick, j;
    for (tick = 0; tick < TICKS; tick++) {
        const double t = tick / RATE_HZ;
        /* Joint j: alpha_j(t) = 0.3 + 0.2 j + 0.4 sin((1 + j) t), d_j(t) = 0.1 j + 0.05 sin(2 t). */
        for (j = 0; j < 3; j++) {
            sine_series(0.3 + 0.2 * j, 0.4, 1.0 + j, t, &motion[ARM_FK_JOINT_AT(j, 0, 0)]);
            sine_series(0.1 * j, 0.05, 2.0, t, &motion[ARM_FK_JOINT_AT(j, 1, 0)]);
        }
        arm_fk(motion, target);          /* the sampled target of this tick */
        arm_ik(target, joints, status);  /* both branches, branch-free, fixed time */
        {
            int b = -1, c;
            for (c = 0; c < 2; c++) {
                if (status[c] == ARM_VALID &&
                    (b < 0 || distance(joints, c, motion) < distance(joints, b, motion))) {
                    b = c;
                }
            }
            printf("%d %.17g %d %u", tick, t, b, (unsigned)status[b < 0 ? 0 : b]);
            for (j = 0; j < 3; j++) {
                if (b >= 0) {
                    const real *h = &joints[ARM_IK_JOINT_AT(b, j, 0, 0)];
                    printf(" %.17g %.17g", (double)h[1], (double)h[ARM_K + 1]);  /* c[1] * 1! = first derivative */
                } else {
                    printf(" nan nan");
                }
            }
            printf("\n");
        }
    }
    return 0;
}
