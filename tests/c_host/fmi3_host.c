/*
 * A plain FMI 3.0 co-simulation host in C: several instances side by side in one process
 * (tests/test_standalone.py). The FMI 3.0 counterpart of multi_host.c, with the same arguments:
 *
 * usage: fmi3_host STEP N_STEPS FREQUENCY CYCLES SPEC [SPEC ...]
 *   SPEC = BINARY INSTANTIATION_TOKEN RESOURCE_PATH INPUTS OUTPUTS   (five arguments)
 *   INPUTS  = comma-separated vr:offset:amplitude (Float64); the input is offset + amplitude sin(2 pi f t)
 *   OUTPUTS = comma-separated value references (Float64), read before each step
 * Prints "cycle instance t y1 y2 ..."; the FMUs' log goes to stderr.
 * Exit: 0 on success, 3 load failure, 4 an FMI call failed or the instantiation returned NULL.
 */
#include <dlfcn.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi3Instance;
typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef void (*Log)(void *, fmi3Status, const char *, const char *);

typedef struct {
    fmi3Instance (*instantiate)(const char *, const char *, const char *, bool, bool, bool, bool,
                                const unsigned int[], size_t, void *, Log, void *);
    fmi3Status (*enter_init)(fmi3Instance, bool, double, double, bool, double);
    fmi3Status (*exit_init)(fmi3Instance);
    fmi3Status (*terminate)(fmi3Instance);
    fmi3Status (*set)(fmi3Instance, const unsigned int[], size_t, const double[], size_t);
    fmi3Status (*get)(fmi3Instance, const unsigned int[], size_t, double[], size_t);
    fmi3Status (*do_step)(fmi3Instance, double, double, bool, bool *, bool *, bool *, double *);
    void (*free_instance)(fmi3Instance);
    const char *token, *resources;
    size_t nin, nout;
    unsigned int in[32], out[64];
    double offset[32], amplitude[32];
    fmi3Instance c;
} Instance;

static void logger(void *env, fmi3Status status, const char *category, const char *message) {
    fprintf(stderr, "[%s] status %d %s: %s\n", env ? (const char *)env : "?", (int)status, category ? category : "",
            message ? message : "");
}

static void *sym(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "fmi3_host: %s not found: %s\n", name, dlerror());
        exit(3);
    }
    return f;
}

#define CHECK(call, what)                                                                       \
    do {                                                                                        \
        fmi3Status s_ = (call);                                                                 \
        if (s_ != fmi3OK) {                                                                     \
            fprintf(stderr, "fmi3_host: %s returned status %d (instance %d)\n", what, (int)s_, i); \
            return 4;                                                                           \
        }                                                                                       \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 10 || (argc - 5) % 5 != 0) {
        fprintf(stderr, "usage: fmi3_host STEP N_STEPS FREQUENCY CYCLES SPEC [SPEC ...] "
                        "(SPEC = BINARY TOKEN RESOURCE_PATH INPUTS OUTPUTS)\n");
        return 2;
    }
    double h = atof(argv[1]), freq = atof(argv[3]);
    int n = atoi(argv[2]), cycles = atoi(argv[4]), m = (argc - 5) / 5;
    Instance *inst = calloc((size_t)m, sizeof *inst);
    static char names[64][32];
    for (int i = 0; i < m; i++) {
        char **a = argv + 5 + 5 * i, *tok, *save;
        void *lib = dlopen(a[0], RTLD_NOW | RTLD_LOCAL);
        if (!lib) {
            fprintf(stderr, "fmi3_host: dlopen failed: %s\n", dlerror());
            return 3;
        }
        Instance *x = &inst[i];
        *(void **)&x->instantiate = sym(lib, "fmi3InstantiateCoSimulation");
        *(void **)&x->enter_init = sym(lib, "fmi3EnterInitializationMode");
        *(void **)&x->exit_init = sym(lib, "fmi3ExitInitializationMode");
        *(void **)&x->terminate = sym(lib, "fmi3Terminate");
        *(void **)&x->set = sym(lib, "fmi3SetFloat64");
        *(void **)&x->get = sym(lib, "fmi3GetFloat64");
        *(void **)&x->do_step = sym(lib, "fmi3DoStep");
        *(void **)&x->free_instance = sym(lib, "fmi3FreeInstance");
        x->token = a[1];
        x->resources = a[2];
        for (tok = strtok_r(a[3], ",", &save); tok && x->nin < 32; tok = strtok_r(NULL, ",", &save)) {
            unsigned vr;
            double off, amp;
            if (sscanf(tok, "%u:%lf:%lf", &vr, &off, &amp) != 3) return 2;
            x->in[x->nin] = vr;
            x->offset[x->nin] = off;
            x->amplitude[x->nin++] = amp;
        }
        for (tok = strtok_r(a[4], ",", &save); tok && x->nout < 64; tok = strtok_r(NULL, ",", &save))
            x->out[x->nout++] = (unsigned int)strtoul(tok, NULL, 10);
    }
    for (int cycle = 0; cycle < cycles; cycle++) {
        int i;
        for (i = 0; i < m; i++) {
            snprintf(names[i % 64], sizeof names[0], "inst%d", i);
            inst[i].c = inst[i].instantiate(names[i % 64], inst[i].token, inst[i].resources, false, true, false, false,
                                            NULL, 0, names[i % 64], logger, NULL);
            if (!inst[i].c) {
                fprintf(stderr, "fmi3_host: fmi3InstantiateCoSimulation returned NULL (instance %d)\n", i);
                return 4;
            }
            CHECK(inst[i].enter_init(inst[i].c, false, 0.0, 0.0, false, 0.0), "fmi3EnterInitializationMode");
            CHECK(inst[i].exit_init(inst[i].c), "fmi3ExitInitializationMode");
        }
        for (int k = 0; k < n; k++) {
            double t = k * h, s = sin(2.0 * M_PI * freq * t);
            for (i = 0; i < m; i++) {
                Instance *x = &inst[i];
                double u[32], y[64], last;
                bool event, terminate, early;
                for (size_t j = 0; j < x->nin; j++) u[j] = x->offset[j] + x->amplitude[j] * s;
                CHECK(x->set(x->c, x->in, x->nin, u, x->nin), "fmi3SetFloat64");
                CHECK(x->get(x->c, x->out, x->nout, y, x->nout), "fmi3GetFloat64");
                printf("%d %d %.17g", cycle, i, t);
                for (size_t j = 0; j < x->nout; j++) printf(" %.17g", y[j]);
                putchar('\n');
                CHECK(x->do_step(x->c, t, h, true, &event, &terminate, &early, &last), "fmi3DoStep");
            }
        }
        for (i = 0; i < m; i++) {
            CHECK(inst[i].terminate(inst[i].c), "fmi3Terminate");
            inst[i].free_instance(inst[i].c);
        }
    }
    free(inst);
    return 0;
}
