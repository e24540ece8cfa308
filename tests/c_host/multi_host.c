/*
 * A plain FMI 2.0 co-simulation host in C that runs several FMU instances side by side
 * in one process (tests/test_standalone.py): what a vehicle tool with no Python does.
 *
 * usage: multi_host STEP N_STEPS FREQUENCY CYCLES SPEC [SPEC ...]
 *   SPEC = BINARY GUID RESOURCE_URI INPUTS OUTPUTS   (five arguments)
 *   INPUTS  = comma-separated vr:offset:amplitude; the input is offset + amplitude sin(2 pi f t)
 *   OUTPUTS = comma-separated value references, read before each step
 * Every instance is instantiated, initialised and stepped N_STEPS times in lockstep, then
 * terminated and freed; that is repeated CYCLES times (instantiate, free, instantiate again).
 * Prints "cycle instance t y1 y2 ..." per instance and communication point; the FMUs' log (logging
 * on) goes to stderr.
 * Exit: 0 on success, 3 load failure, 4 an FMI call failed or fmi2Instantiate returned NULL.
 *
 * Compiled with -DEMBED_PYTHON (and linked with a libpython) it is a tool that embeds its own
 * Python: it starts that interpreter before loading any FMU and prints its version on stderr.
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef EMBED_PYTHON
#include <Python.h>
#endif

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef const char *fmi2String;
typedef int fmi2Boolean;
typedef double fmi2Real;
typedef unsigned int fmi2ValueReference;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    fmi2Component (*instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                                 fmi2Boolean, fmi2Boolean);
    fmi2Status (*setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*enter_init)(fmi2Component);
    fmi2Status (*exit_init)(fmi2Component);
    fmi2Status (*terminate)(fmi2Component);
    fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*do_step)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    void (*free_instance)(fmi2Component);
    const char *guid, *resources;
    size_t nin, nout;
    fmi2ValueReference in[32], out[64];
    double offset[32], amplitude[32];
    fmi2Component c;
} Instance;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list ap;
    (void)env;
    fprintf(stderr, "[%s] status %d %s: ", name ? name : "?", (int)status, category ? category : "");
    va_start(ap, message);
    vfprintf(stderr, message ? message : "", ap);
    va_end(ap);
    fputc('\n', stderr);
}

static void *sym(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "multi_host: %s not found: %s\n", name, dlerror());
        exit(3);
    }
    return f;
}

#define CHECK(call, what)                                                                    \
    do {                                                                                     \
        fmi2Status s_ = (call);                                                              \
        if (s_ != fmi2OK) {                                                                  \
            fprintf(stderr, "multi_host: %s returned status %d (instance %d)\n", what, (int)s_, i); \
            return 4;                                                                        \
        }                                                                                    \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 10 || (argc - 5) % 5 != 0) {
        fprintf(stderr, "usage: multi_host STEP N_STEPS FREQUENCY CYCLES SPEC [SPEC ...] "
                        "(SPEC = BINARY GUID RESOURCE_URI INPUTS OUTPUTS)\n");
        return 2;
    }
    double h = atof(argv[1]), freq = atof(argv[3]);
    int n = atoi(argv[2]), cycles = atoi(argv[4]), m = (argc - 5) / 5;
    Instance *inst = calloc((size_t)m, sizeof *inst);
#ifdef EMBED_PYTHON
    Py_InitializeEx(0);
    fprintf(stderr, "multi_host: embedded Python %s\n", Py_GetVersion());
    PyEval_SaveThread(); /* the FMUs take the GIL per call */
#endif
    char name[64];
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    for (int i = 0; i < m; i++) {
        char **a = argv + 5 + 5 * i, *tok, *save;
        void *lib = dlopen(a[0], RTLD_NOW | RTLD_LOCAL);
        if (!lib) {
            fprintf(stderr, "multi_host: dlopen failed: %s\n", dlerror());
            return 3;
        }
        Instance *x = &inst[i];
        *(void **)&x->instantiate = sym(lib, "fmi2Instantiate");
        *(void **)&x->setup = sym(lib, "fmi2SetupExperiment");
        *(void **)&x->enter_init = sym(lib, "fmi2EnterInitializationMode");
        *(void **)&x->exit_init = sym(lib, "fmi2ExitInitializationMode");
        *(void **)&x->terminate = sym(lib, "fmi2Terminate");
        *(void **)&x->set_real = sym(lib, "fmi2SetReal");
        *(void **)&x->get_real = sym(lib, "fmi2GetReal");
        *(void **)&x->do_step = sym(lib, "fmi2DoStep");
        *(void **)&x->free_instance = sym(lib, "fmi2FreeInstance");
        x->guid = a[1];
        x->resources = a[2];
        for (tok = strtok_r(a[3], ",", &save); tok && x->nin < 32; tok = strtok_r(NULL, ",", &save)) {
            unsigned vr;
            double off, amp;
            if (sscanf(tok, "%u:%lf:%lf", &vr, &off, &amp) != 3) {
                fprintf(stderr, "multi_host: bad input spec %s\n", tok);
                return 2;
            }
            x->in[x->nin] = vr;
            x->offset[x->nin] = off;
            x->amplitude[x->nin++] = amp;
        }
        for (tok = strtok_r(a[4], ",", &save); tok && x->nout < 64; tok = strtok_r(NULL, ",", &save))
            x->out[x->nout++] = (fmi2ValueReference)strtoul(tok, NULL, 10);
    }
    for (int cycle = 0; cycle < cycles; cycle++) {
        int i;
        for (i = 0; i < m; i++) {
            snprintf(name, sizeof name, "inst%d", i);
            inst[i].c = inst[i].instantiate(name, fmi2CoSimulation, inst[i].guid, inst[i].resources, &cb, 0, 1);
            if (!inst[i].c) {
                fprintf(stderr, "multi_host: fmi2Instantiate returned NULL (instance %d)\n", i);
                return 4;
            }
            CHECK(inst[i].setup(inst[i].c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
            CHECK(inst[i].enter_init(inst[i].c), "fmi2EnterInitializationMode");
            CHECK(inst[i].exit_init(inst[i].c), "fmi2ExitInitializationMode");
        }
        for (int k = 0; k < n; k++) {
            double t = k * h, s = sin(2.0 * M_PI * freq * t);
            for (i = 0; i < m; i++) {
                Instance *x = &inst[i];
                fmi2Real u[32], y[64];
                for (size_t j = 0; j < x->nin; j++) u[j] = x->offset[j] + x->amplitude[j] * s;
                CHECK(x->set_real(x->c, x->in, x->nin, u), "fmi2SetReal");
                CHECK(x->get_real(x->c, x->out, x->nout, y), "fmi2GetReal");
                printf("%d %d %.17g", cycle, i, t);
                for (size_t j = 0; j < x->nout; j++) printf(" %.17g", y[j]);
                putchar('\n');
                CHECK(x->do_step(x->c, t, h, 1), "fmi2DoStep");
            }
        }
        for (i = 0; i < m; i++) {
            CHECK(inst[i].terminate(inst[i].c), "fmi2Terminate");
            inst[i].free_instance(inst[i].c);
        }
    }
    free(inst);
    return 0; /* no dlclose: as most hosts, the libraries stay loaded until exit */
}
