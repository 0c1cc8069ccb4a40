/*
 * A fixed-rate control loop over a sampled hyper-state trajectory, using the
 * straight-line IK kernel emitted by hmd (paper_arm.h, prefix `arm`, order >= 1).
 *
 * Every tick (1 kHz here) the loop receives the target hyper-state of the tool:
 * pose, velocity, acceleration, ... as an HMD tensor. In this demo the sampled
 * trajectory is synthesized with arm_fk from a smooth joint motion (a planner would
 * provide it in a real controller). arm_ik returns both branches; the loop uses the
 * primary branch (0) when its status is ARM_VALID and prints the joint rates
 * (alpha' in rad/s, d' in length units/s) that a velocity-controlled drive would get.
 *
 * Output, one line per tick: tick t status0 alpha1' d1' alpha2' d2' alpha3' d3'
 */
#include <stdio.h>
#include <math.h>
#include "paper_arm.h"

#define TICKS 50
#define RATE_HZ 1000.0

/* Taylor coefficients c[0..K) of a0 + a1 sin(w t) at time t (c[k] = k-th derivative / k!). */
static void sine_series(double a0, double a1, double w, double t, double *c)
{
    double f = 1.0;
    int k;
    for (k = 0; k < ARM_K; k++) {
        /* k-th derivative of sin(w t) is w^k sin(w t + k pi / 2). */
        double d = a1 * pow(w, (double)k) * sin(w * t + k * 1.5707963267948966);
        if (k > 0) f *= (double)k;
        c[k] = (k == 0 ? a0 : 0.0) + d / f;
    }
}

int main(void)
{
    static double motion[ARM_FK_JOINTS_LEN], target[ARM_TARGET_LEN], joints[ARM_JOINTS_LEN];
    uint32_t status[ARM_STATUS_LEN];
    int tick, j;
    for (tick = 0; tick < TICKS; tick++) {
        const double t = tick / RATE_HZ;
        /* Joint j: alpha_j(t) = 0.3 + 0.2 j + 0.4 sin((1 + j) t), d_j(t) = 0.1 j + 0.05 sin(2 t). */
        for (j = 0; j < 3; j++) {
            sine_series(0.3 + 0.2 * j, 0.4, 1.0 + j, t, &motion[j * 2 * ARM_K]);
            sine_series(0.1 * j, 0.05, 2.0, t, &motion[j * 2 * ARM_K + ARM_K]);
        }
        arm_fk(motion, target);          /* the sampled target of this tick */
        arm_ik(target, joints, status);  /* both branches, branch-free, fixed time */
        printf("%d %.17g %u", tick, t, (unsigned)status[0]);
        for (j = 0; j < 3; j++) {
            const double *h = &joints[j * 2 * ARM_K];  /* branch 0, joint j */
            if (status[0] == ARM_VALID) {
                printf(" %.17g %.17g", h[1], h[ARM_K + 1]);  /* first derivatives: c[1] * 1! */
            } else {
                printf(" nan nan");
            }
        }
        printf("\n");
    }
    return 0;
}
