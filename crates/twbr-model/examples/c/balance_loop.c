/* The balance controller as C firmware would run it, in single precision: every
 * TWBR_FLEXIBLE_TWBR_GAIN_DT seconds the controller samples the state and sets
 * u = u* - K (x_d - x_d*) from the gain header `twbr lqr --c-header` wrote; the torque is
 * held until the next sample. The robot itself is the generated model integrated by RK4
 * at 1 ms (what a simulator, or an observer's prediction, would do), all in float.
 *
 * It starts with both trunk bodies tilted 0.1 rad beyond the operating point, runs 5 s,
 * prints the pitch angles every second and exits 0 when it ends within 0.01 rad of the
 * operating point, 1 otherwise.
 *
 * Build (from the repository root, gain.h in the current folder):
 *   gcc -std=c99 -Wall -Wextra -Werror -pedantic -I. -Icrates/twbr-model/c \
 *       crates/twbr-model/examples/c/balance_loop.c crates/twbr-model/c/twbr_flexible_twbr.c -lm
 */
#include <math.h>
#include <stdio.h>

#include "gain.h"
#include "twbr_flexible_twbr.h"

enum { NQ = TWBR_FLEXIBLE_TWBR_NQ, NK = TWBR_FLEXIBLE_TWBR_NK, NU = TWBR_FLEXIBLE_TWBR_NU,
       NX = TWBR_FLEXIBLE_TWBR_NX, ND = TWBR_FLEXIBLE_TWBR_GAIN_ND };

/* u = u* - K (x_d - x_d*), in float. */
static void control(const float x[NX], float u[NU]) {
    int i, j;
    for (i = 0; i < NU; ++i) {
        float v = (float)twbr_flexible_twbr_gain_u0[i];
        for (j = 0; j < ND; ++j) {
            int s = twbr_flexible_twbr_gain_design[j];
            v -= (float)twbr_flexible_twbr_gain_k[i][j] * (x[s] - (float)twbr_flexible_twbr_gain_x0[s]);
        }
        u[i] = v;
    }
}

/* dx = [q_dot, qr_ddot] at x under u; 0 on success. */
static int derivative(const float x[NX], const float u[NU], const float p[], float dx[NX]) {
    return twbr_flexible_twbr_state_derivative_f32(x, x + NQ, u, p, dx, dx + NQ);
}

/* One RK4 step of h seconds. */
static int rk4(float x[NX], const float u[NU], const float p[], float h) {
    float k1[NX], k2[NX], k3[NX], k4[NX], y[NX];
    int i;
    if (derivative(x, u, p, k1)) return 1;
    for (i = 0; i < NX; ++i) y[i] = x[i] + 0.5f * h * k1[i];
    if (derivative(y, u, p, k2)) return 1;
    for (i = 0; i < NX; ++i) y[i] = x[i] + 0.5f * h * k2[i];
    if (derivative(y, u, p, k3)) return 1;
    for (i = 0; i < NX; ++i) y[i] = x[i] + h * k3[i];
    if (derivative(y, u, p, k4)) return 1;
    for (i = 0; i < NX; ++i) x[i] += h / 6.0f * (k1[i] + 2.0f * k2[i] + 2.0f * k3[i] + k4[i]);
    return 0;
}

int main(void) {
    float p[TWBR_FLEXIBLE_TWBR_NP], x[NX], u[NU];
    const int substeps = (int)(TWBR_FLEXIBLE_TWBR_GAIN_DT / 1e-3 + 0.5); /* 1 ms each */
    const int samples = (int)(5.0 / TWBR_FLEXIBLE_TWBR_GAIN_DT + 0.5);
    const float h = (float)(TWBR_FLEXIBLE_TWBR_GAIN_DT / substeps);
    float worst = 0.0f;
    int k, s, i;
    twbr_flexible_twbr_default_params_f32(p);
    for (i = 0; i < NX; ++i) x[i] = (float)twbr_flexible_twbr_gain_x0[i];
    x[3] += 0.1f; /* theta_b1 */
    x[4] += 0.1f; /* theta_b2 */
    for (k = 0; k < samples; ++k) {
        control(x, u);
        for (s = 0; s < substeps; ++s) {
            if (rk4(x, u, p, h)) {
                printf("the mass matrix is singular at t = %.3f s\n", k * TWBR_FLEXIBLE_TWBR_GAIN_DT);
                return 1;
            }
        }
        if ((k + 1) % (samples / 5) == 0) {
            printf("t = %.1f s  theta_b1 = %+.5f rad  theta_b2 = %+.5f rad  tau = (%+.3f, %+.3f) N m\n",
                   (k + 1) * TWBR_FLEXIBLE_TWBR_GAIN_DT, x[3], x[4], u[0], u[1]);
        }
    }
    for (i = 3; i <= 4; ++i) {
        float e = fabsf(x[i] - (float)twbr_flexible_twbr_gain_x0[i]);
        if (e > worst) worst = e;
    }
    printf("%s: %.5f rad from the operating point after 5 s\n", worst < 0.01f ? "recovered" : "not recovered", worst);
    return worst < 0.01f ? 0 : 1;
}
