/* `cargo xtask bench-fmu`: the native time of one Co-Simulation step of an FMU's binary.
 *
 * step_time SO TOKEN VR VALUE RUNS STEPS BATCH
 *
 * Loads SO (the FMU's binaries/x86_64-linux/<model>.so), instantiates it for
 * Co-Simulation with the instantiation token TOKEN, and RUNS times: resets it, sets the
 * start value of value reference VR to VALUE, initializes, and takes STEPS steps of 1 ms
 * with fmi3DoStep, timed in batches of BATCH steps (CLOCK_MONOTONIC). Prints one line:
 * the median, first and third quartile of the batches' time per step, in ns, and the
 * number of steps timed. Exit codes: 2 usage, 3 loading, 4 a failed FMI call. */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "fmi3FunctionTypes.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int ascending(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    void *so;
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3SetFloat64TYPE *set;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3DoStepTYPE *step;
    fmi3ResetTYPE *reset;
    fmi3Instance c;
    fmi3ValueReference vr;
    fmi3Float64 value, last;
    fmi3Boolean event, stop, early;
    long runs, steps, batch, batches, n = 0, run, b, k;
    double *per_step, h = 1e-3;
    if (argc != 8)
        return 2;
    vr = (fmi3ValueReference)strtoul(argv[3], NULL, 10);
    value = strtod(argv[4], NULL);
    runs = strtol(argv[5], NULL, 10);
    steps = strtol(argv[6], NULL, 10);
    batch = strtol(argv[7], NULL, 10);
    if (runs < 1 || batch < 1 || steps < batch)
        return 2;
    batches = steps / batch;
    per_step = malloc(sizeof(double) * (size_t)(runs * batches));
    so = dlopen(argv[1], RTLD_NOW);
    if (so == NULL || per_step == NULL)
        return 3;
    *(void **)&instantiate = dlsym(so, "fmi3InstantiateCoSimulation");
    *(void **)&set = dlsym(so, "fmi3SetFloat64");
    *(void **)&enter = dlsym(so, "fmi3EnterInitializationMode");
    *(void **)&exit_init = dlsym(so, "fmi3ExitInitializationMode");
    *(void **)&step = dlsym(so, "fmi3DoStep");
    *(void **)&reset = dlsym(so, "fmi3Reset");
    if (!instantiate || !set || !enter || !exit_init || !step || !reset)
        return 3;
    c = instantiate("step_time", argv[2], NULL, 0, 0, 0, 0, NULL, 0, NULL, NULL, NULL);
    if (c == NULL)
        return 3;
    for (run = 0; run < runs; run++) {
        double t = 0.0;
        if (reset(c) || set(c, &vr, 1, &value, 1) || enter(c, 0, 0.0, 0.0, 0, 0.0) ||
            exit_init(c))
            return 4;
        for (b = 0; b < batches; b++) {
            double t0 = now();
            for (k = 0; k < batch; k++) {
                if (step(c, t, h, 1, &event, &stop, &early, &last) != fmi3OK)
                    return 4;
                t += h;
            }
            per_step[n++] = (now() - t0) / (double)batch;
        }
    }
    qsort(per_step, (size_t)n, sizeof(double), ascending);
    printf("%.2f %.2f %.2f %ld\n", per_step[n / 2] * 1e9, per_step[n / 4] * 1e9,
           per_step[(3 * n) / 4] * 1e9, n * batch);
    return 0;
}
