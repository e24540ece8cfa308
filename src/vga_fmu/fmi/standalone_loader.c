/*
 * Loader of a standalone vga-fmu FMU (FMI 2.0, or FMI 3.0 with -DVGA_FMI3; Linux x86_64).
 *
 * This file becomes binaries/linux64/<modelIdentifier>.so (FMI 3.0: binaries/x86_64-linux/) of a
 * standalone FMU
 * (vga_fmu.fmi.standalone compiles it at build time with the system C
 * compiler). It holds no model equation: it makes sure a Python interpreter
 * runs in the process and forwards every fmi2 call to pythonfmu's own wrapper,
 * which the FMU carries as resources/python-runtime/lib/pythonfmu-export.so (FMI 3.0: pythonfmu3's).
 *
 * At fmi2Instantiate:
 *  - an interpreter already initialised in the process (a Python host such as
 *    fmpy, a tool that embeds Python, or another standalone FMU's) is used; a
 *    second one is never started;
 *  - otherwise the FMU's own libpython (resources/python-runtime/lib) is loaded
 *    (RTLD_GLOBAL, as pythonfmu's wrapper resolves its Py* symbols from the
 *    process) and initialised with an isolated configuration whose home and
 *    module search path are inside the FMU: PYTHONHOME, PYTHONPATH and every
 *    other PYTHON* variable are neither read nor changed, site is not
 *    imported, no bytecode is written, no signal handler is installed. The
 *    main thread state is then released, as pythonfmu expects of an
 *    interpreter it did not start.
 * The resource URI is handed to the wrapper decoded (pythonfmu 0.7 decodes "%20" only and
 * crashes on a folder whose path holds another escaped character).
 * Everything that can be checked before the interpreter starts (the runtime
 * files, the library's version, a libpython of another version already loaded
 * but not initialised) is checked; on failure the reason goes to the host's
 * logger and fmi2Instantiate returns NULL. Nothing here exits the process.
 *
 * At process exit the loader resets pythonfmu's interpreter holder before
 * pythonfmu's own static destructor runs (an atexit handler registered after
 * the wrapper is loaded runs before the wrapper's): pythonfmu 0.7 would
 * otherwise release a freed shared_ptr block in its library destructor (see
 * vga_fmu/fmi/exit_guard.py). The interpreter it started is left to the
 * process's end (never finalised under the host).
 *
 * Compile: cc -O2 -shared -fPIC -fvisibility=hidden -I<Python include>
 *          -DVGA_PY_VERSION='"3.11"' -DVGA_LIBPYTHON='"libpython3.11.so.1.0"'
 *          -Wl,-z,nodelete -o <id>.so standalone_loader.c -ldl -lpthread
 * Python.h is used for the PyConfig layout only; no libpython is linked.
 */
#define _GNU_SOURCE
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifndef VGA_PY_VERSION
#error "VGA_PY_VERSION (e.g. \"3.11\") must be defined"
#endif
#ifndef VGA_LIBPYTHON
#error "VGA_LIBPYTHON (e.g. \"libpython3.11.so.1.0\") must be defined"
#endif

#define EXPORT __attribute__((visibility("default")))
#define RUNTIME "python-runtime"
#define WRAPPER "pythonfmu-export.so"

/* ---- FMI 2.0 types (FMI 2.0 standard, section 2.1) ---- */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* ---- the wrapper's functions ---- */
#define FMI2_FUNCTIONS(X)                                                                                          \
    X(fmi2Status, fmi2SetDebugLogging, (fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]),       \
      (c, on, n, cat))                                                                                             \
    X(fmi2Status, fmi2SetupExperiment,                                                                             \
      (fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real t0, fmi2Boolean stopDef, fmi2Real t1),          \
      (c, tolDef, tol, t0, stopDef, t1))                                                                           \
    X(fmi2Status, fmi2EnterInitializationMode, (fmi2Component c), (c))                                           \
    X(fmi2Status, fmi2ExitInitializationMode, (fmi2Component c), (c))                                            \
    X(fmi2Status, fmi2Terminate, (fmi2Component c), (c))                                                         \
    X(fmi2Status, fmi2Reset, (fmi2Component c), (c))                                                             \
    X(fmi2Status, fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]),          \
      (c, vr, n, v))                                                                                               \
    X(fmi2Status, fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]),    \
      (c, vr, n, v))                                                                                               \
    X(fmi2Status, fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]),    \
      (c, vr, n, v))                                                                                               \
    X(fmi2Status, fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]),      \
      (c, vr, n, v))                                                                                               \
    X(fmi2Status, fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]),    \
      (c, vr, n, v))                                                                                               \
    X(fmi2Status, fmi2SetInteger,                                                                                  \
      (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]), (c, vr, n, v))            \
    X(fmi2Status, fmi2SetBoolean,                                                                                  \
      (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]), (c, vr, n, v))            \
    X(fmi2Status, fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]), \
      (c, vr, n, v))                                                                                               \
    X(fmi2Status, fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s))                                   \
    X(fmi2Status, fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate s), (c, s))                                    \
    X(fmi2Status, fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s))                                  \
    X(fmi2Status, fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate s, size_t *n), (c, s, n))           \
    X(fmi2Status, fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n), (c, s, b, n)) \
    X(fmi2Status, fmi2DeSerializeFMUstate, (fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s),      \
      (c, b, n, s))                                                                                                \
    X(fmi2Status, fmi2GetDirectionalDerivative,                                                                    \
      (fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz,          \
       const fmi2Real dv[], fmi2Real dz[]),                                                                        \
      (c, u, nu, z, nz, dv, dz))                                                                                   \
    X(fmi2Status, fmi2SetRealInputDerivatives,                                                                     \
      (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]),       \
      (c, vr, n, o, v))                                                                                            \
    X(fmi2Status, fmi2GetRealOutputDerivatives,                                                                    \
      (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]),             \
      (c, vr, n, o, v))                                                                                            \
    X(fmi2Status, fmi2DoStep, (fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean nsp), (c, t, h, nsp))        \
    X(fmi2Status, fmi2CancelStep, (fmi2Component c), (c))                                                        \
    X(fmi2Status, fmi2GetStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Status *v), (c, k, v))            \
    X(fmi2Status, fmi2GetRealStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Real *v), (c, k, v))          \
    X(fmi2Status, fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Integer *v), (c, k, v))    \
    X(fmi2Status, fmi2GetBooleanStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v), (c, k, v))    \
    X(fmi2Status, fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind k, fmi2String *v), (c, k, v))

#ifndef VGA_FMI3
#define DECLARE_POINTER(ret, name, params, args) static ret(*p_##name) params;
FMI2_FUNCTIONS(DECLARE_POINTER)
static fmi2Component (*p_fmi2Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                          const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
static void (*p_fmi2FreeInstance)(fmi2Component);
#endif
static void (*p_finalize)(void);

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static void *wrapper;  /* pythonfmu's wrapper, once loaded */

/* ---- helpers ---- */

/* FMI 3.0: the logger of the instantiation in progress (cb is NULL then) */
static __thread void (*log3)(void *env, int status, const char *category, const char *message);
static __thread void *log3_env;

static void report(const fmi2CallbackFunctions *cb, fmi2String instance, const char *fmt, ...) {
    char msg[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (cb && cb->logger)
        cb->logger(cb->componentEnvironment, instance ? instance : "", fmi2Error, "logStatusError", "%s", msg);
    else if (log3)
        log3(log3_env, 3 /* fmi3Error */, "logStatusError", msg);
    else
        fprintf(stderr, "%s: %s\n", instance ? instance : "standalone FMU", msg);
}

static int is_file(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int is_dir(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* The local path of a file: URI ("file:///p", "file:/p", "file://localhost/p"), every %XX decoded;
 * 0 if it is no such URI. */
static int uri_to_path(const char *uri, char *out, size_t size) {
    const char *p;
    size_t n = 0;
    if (!uri || strncmp(uri, "file:", 5) != 0) return 0;
    p = uri + 5;
    if (strncmp(p, "///", 3) == 0)
        p += 2;
    else if (strncmp(p, "//localhost/", 12) == 0)
        p += 11;
    else if (p[0] == '/' && p[1] == '/')
        return 0; /* another host */
    if (*p != '/') return 0;
    for (; *p; p++) {
        char c = *p;
        if (c == '%') {
            int hi = hexval(p[1]), lo = hi < 0 ? -1 : hexval(p[2]);
            if (hi < 0 || lo < 0) return 0;
            c = (char)(hi * 16 + lo);
            p += 2;
        }
        if (n + 1 >= size) return 0;
        out[n++] = c;
    }
    while (n > 1 && out[n - 1] == '/') n--;
    out[n] = '\0';
    return 1;
}

/* The FMU's resources folder: from the resource URI, or else from this binary's own path
 * (binaries/linux64/<id>.so -> resources). 0 if neither holds the runtime. */
static int resources_folder(fmi2String uri, char *out, size_t size) {
    char probe[4096];
    Dl_info info;
    if (uri_to_path(uri, out, size)) {
        snprintf(probe, sizeof probe, "%s/" RUNTIME, out);
        if (is_dir(probe)) return 1;
    }
    if (dladdr((void *)&resources_folder, &info) && info.dli_fname) {
        char *slash;
        snprintf(out, size, "%s", info.dli_fname);
        for (int k = 0; k < 3; k++) { /* <id>.so, linux64, binaries */
            slash = strrchr(out, '/');
            if (!slash) return 0;
            *slash = '\0';
        }
        if (strlen(out) + 11 >= size) return 0;
        strcat(out, "/resources");
        snprintf(probe, sizeof probe, "%s/" RUNTIME, out);
        if (is_dir(probe)) return 1;
    }
    return 0;
}

static int status_failed(PyStatus s) { return s._type != 0; /* _PyStatus_TYPE_OK */ }

/* Start the FMU's own interpreter, or use the one in the process. 1 on success. */
static int ensure_python(const char *res, const fmi2CallbackFunctions *cb, fmi2String instance) {
    int (*is_init)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    const char *(*get_version)(void);
    char home[4096], lib[4096], stdlib[4096], dynload[4096], probe[4096];
    void *py;

    if (is_init && is_init()) return 1; /* a Python host, or an earlier standalone FMU: use it */
    if (is_init) {
        /* a libpython is loaded but not initialised (e.g. LD_PRELOAD in a C host) */
        get_version = (const char *(*)(void))dlsym(RTLD_DEFAULT, "Py_GetVersion");
        if (!get_version || strncmp(get_version(), VGA_PY_VERSION ".", strlen(VGA_PY_VERSION) + 1) != 0) {
            report(cb, instance, "the process has a libpython %s loaded but not initialised; this FMU carries "
                   "Python " VGA_PY_VERSION " and cannot start a second library: remove the other libpython "
                   "from the host (LD_PRELOAD) or start its interpreter first", get_version ? get_version() : "?");
            return 0;
        }
    }
    snprintf(home, sizeof home, "%s/" RUNTIME, res);
    snprintf(lib, sizeof lib, "%s/lib/" VGA_LIBPYTHON, home);
    snprintf(stdlib, sizeof stdlib, "%s/lib/python" VGA_PY_VERSION, home);
    snprintf(dynload, sizeof dynload, "%s/lib-dynload", stdlib);
    if (!is_init && !is_file(lib)) {
        report(cb, instance, "the FMU's Python runtime is incomplete: %s is missing", lib);
        return 0;
    }
    snprintf(probe, sizeof probe, "%s/os.py", stdlib);
    if (!is_file(probe)) {
        report(cb, instance, "the FMU's Python " VGA_PY_VERSION " standard library is missing: no %s", probe);
        return 0;
    }
    snprintf(probe, sizeof probe, "%s/encodings/__init__.py", stdlib);
    if (!is_file(probe)) {
        report(cb, instance, "the FMU's Python standard library is incomplete: no %s", probe);
        return 0;
    }
    if (!is_init) {
        py = dlopen(lib, RTLD_NOW | RTLD_GLOBAL);
        if (!py) {
            report(cb, instance, "cannot load the FMU's Python library %s: %s", lib, dlerror());
            return 0;
        }
        get_version = (const char *(*)(void))dlsym(py, "Py_GetVersion");
        if (!get_version || strncmp(get_version(), VGA_PY_VERSION ".", strlen(VGA_PY_VERSION) + 1) != 0) {
            report(cb, instance, "the FMU's Python library %s is version %s, not " VGA_PY_VERSION, lib,
                   get_version ? get_version() : "?");
            return 0;
        }
    } else {
        py = RTLD_DEFAULT;
    }
#define RESOLVE(type, name)                                                                       \
    __typeof__(&name) name##_ = (__typeof__(&name))dlsym(py, #name);                              \
    if (!name##_) {                                                                               \
        report(cb, instance, "the Python library lacks %s: %s", #name, dlerror());                \
        return 0;                                                                                 \
    }
    RESOLVE(_, PyPreConfig_InitIsolatedConfig)
    RESOLVE(_, Py_PreInitialize)
    RESOLVE(_, PyConfig_InitIsolatedConfig)
    RESOLVE(_, PyConfig_SetBytesString)
    RESOLVE(_, PyWideStringList_Append)
    RESOLVE(_, Py_DecodeLocale)
    RESOLVE(_, PyMem_RawFree)
    RESOLVE(_, Py_InitializeFromConfig)
    RESOLVE(_, PyConfig_Clear)
    RESOLVE(_, PyEval_SaveThread)
#undef RESOLVE
    PyPreConfig pre;
    PyPreConfig_InitIsolatedConfig_(&pre);
    pre.utf8_mode = 1; /* file names and I/O in UTF-8 whatever the host's locale (env -i: C locale) */
    PyStatus st = Py_PreInitialize_(&pre);
    if (status_failed(st)) {
        report(cb, instance, "Python pre-initialisation failed: %s%s%s", st.func ? st.func : "",
               st.func ? ": " : "", st.err_msg ? st.err_msg : "?");
        return 0;
    }
    PyConfig config;
    PyConfig_InitIsolatedConfig_(&config); /* no PYTHON* variable read, no user site, no argv parsing */
    config.site_import = 0;
    config.write_bytecode = 0;            /* never write into the FMU's folder */
    config.install_signal_handlers = 0;   /* the host keeps its signals */
    config.pathconfig_warnings = 0;
    config.module_search_paths_set = 1;
    const char *paths[2] = {stdlib, dynload};
    const char *what = "home";
    st = PyConfig_SetBytesString_(&config, &config.home, home);
    if (!status_failed(st)) {
        what = "program_name";
        st = PyConfig_SetBytesString_(&config, &config.program_name, "python" VGA_PY_VERSION);
    }
    for (int k = 0; k < 2 && !status_failed(st); k++) {
        wchar_t *w = Py_DecodeLocale_(paths[k], NULL);
        what = "module_search_paths";
        if (!w) {
            report(cb, instance, "cannot decode the path %s", paths[k]);
            PyConfig_Clear_(&config);
            return 0;
        }
        st = PyWideStringList_Append_(&config.module_search_paths, w);
        PyMem_RawFree_(w);
    }
    if (status_failed(st)) {
        report(cb, instance, "Python configuration (%s) failed: %s", what, st.err_msg ? st.err_msg : "?");
        PyConfig_Clear_(&config);
        return 0;
    }
    st = Py_InitializeFromConfig_(&config);
    PyConfig_Clear_(&config);
    if (status_failed(st)) {
        report(cb, instance, "the FMU's Python interpreter did not start: %s%s%s", st.func ? st.func : "",
               st.func ? ": " : "", st.err_msg ? st.err_msg : "?");
        return 0;
    }
    PyEval_SaveThread_(); /* release the GIL: pythonfmu takes it with PyGILState_Ensure per call */
    return 1;
}

#ifdef VGA_FMI3
/* ---- FMI 3.0: every function but fmi3GetVersion and the three instantiations is a jump through a
 * pointer to the wrapper's function (x86_64: the arguments pass through untouched); until the
 * wrapper is loaded the pointer leads to a function that returns fmi3Error ---- */
#define FMI3_FORWARDED(X)                                                                                      \
    X(fmi3SetDebugLogging) X(fmi3FreeInstance) X(fmi3EnterInitializationMode) X(fmi3ExitInitializationMode)  \
    X(fmi3EnterEventMode) X(fmi3Terminate) X(fmi3Reset) X(fmi3GetFloat32) X(fmi3GetFloat64) X(fmi3GetInt8)     \
    X(fmi3GetUInt8) X(fmi3GetInt16) X(fmi3GetUInt16) X(fmi3GetInt32) X(fmi3GetUInt32) X(fmi3GetInt64)         \
    X(fmi3GetUInt64) X(fmi3GetBoolean) X(fmi3GetString) X(fmi3GetBinary) X(fmi3GetClock) X(fmi3SetFloat32)    \
    X(fmi3SetFloat64) X(fmi3SetInt8) X(fmi3SetUInt8) X(fmi3SetInt16) X(fmi3SetUInt16) X(fmi3SetInt32)         \
    X(fmi3SetUInt32) X(fmi3SetInt64) X(fmi3SetUInt64) X(fmi3SetBoolean) X(fmi3SetString) X(fmi3SetBinary)     \
    X(fmi3SetClock) X(fmi3GetNumberOfVariableDependencies) X(fmi3GetVariableDependencies)                    \
    X(fmi3GetFMUState) X(fmi3SetFMUState) X(fmi3FreeFMUState) X(fmi3SerializedFMUStateSize)                  \
    X(fmi3SerializeFMUState) X(fmi3DeserializeFMUState) X(fmi3GetDirectionalDerivative)                      \
    X(fmi3GetAdjointDerivative) X(fmi3EnterConfigurationMode) X(fmi3ExitConfigurationMode)                   \
    X(fmi3GetIntervalDecimal) X(fmi3GetIntervalFraction) X(fmi3GetShiftDecimal) X(fmi3GetShiftFraction)      \
    X(fmi3SetIntervalDecimal) X(fmi3SetIntervalFraction) X(fmi3SetShiftDecimal) X(fmi3SetShiftFraction)      \
    X(fmi3EvaluateDiscreteStates) X(fmi3UpdateDiscreteStates) X(fmi3EnterContinuousTimeMode)                 \
    X(fmi3CompletedIntegratorStep) X(fmi3SetTime) X(fmi3SetContinuousStates)                                 \
    X(fmi3GetContinuousStateDerivatives) X(fmi3GetEventIndicators) X(fmi3GetContinuousStates)                \
    X(fmi3GetNominalsOfContinuousStates) X(fmi3GetNumberOfEventIndicators)                                   \
    X(fmi3GetNumberOfContinuousStates) X(fmi3EnterStepMode) X(fmi3GetOutputDerivatives) X(fmi3DoStep)        \
    X(fmi3ActivateModelPartition)

static int fmi3_error(void) { return 3; /* fmi3Error */ }
#define DECLARE3(name) __attribute__((used)) static void *p3_##name = (void *)&fmi3_error;
FMI3_FORWARDED(DECLARE3)
#define TRAMPOLINE3(name)                                                                        \
    __asm__(".text\n.globl " #name "\n.type " #name ", @function\n" #name ":\n\tjmp *p3_" #name \
            "(%rip)\n.size " #name ", .-" #name "\n");
FMI3_FORWARDED(TRAMPOLINE3)
static void *p3_cs, *p3_me, *p3_se;

static int load_wrapper3(void *h, const char *path, const fmi2CallbackFunctions *cb, fmi2String instance) {
#define LOOKUP3(name)                      \
    {                                      \
        void *f_ = dlsym(h, #name);        \
        if (f_) p3_##name = f_;            \
    }
    FMI3_FORWARDED(LOOKUP3)
#undef LOOKUP3
    p3_cs = dlsym(h, "fmi3InstantiateCoSimulation");
    p3_me = dlsym(h, "fmi3InstantiateModelExchange");
    p3_se = dlsym(h, "fmi3InstantiateScheduledExecution");
    if (!p3_cs) {
        report(cb, instance, "pythonfmu3's wrapper %s lacks fmi3InstantiateCoSimulation", path);
        return 0;
    }
    return 1;
}
#endif

static void release_at_exit(void) {
    /* before pythonfmu's static destructor of its interpreter holder (registered earlier) */
    if (p_finalize) p_finalize();
}

static int load_wrapper(const char *res, const fmi2CallbackFunctions *cb, fmi2String instance) {
    char path[4096];
    void *h;
    snprintf(path, sizeof path, "%s/" RUNTIME "/lib/" WRAPPER, res);
    h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        report(cb, instance, "cannot load pythonfmu's wrapper %s: %s", path, dlerror());
        return 0;
    }
#ifdef VGA_FMI3
    if (!load_wrapper3(h, path, cb, instance)) return 0;
#else
#define LOOKUP(ret, name, params, args)                                                       \
    if (!(*(void **)&p_##name = dlsym(h, #name))) {                                           \
        report(cb, instance, "pythonfmu's wrapper %s lacks %s", path, #name);                 \
        return 0;                                                                             \
    }
    FMI2_FUNCTIONS(LOOKUP)
    LOOKUP(, fmi2Instantiate, , )
    LOOKUP(, fmi2FreeInstance, , )
#undef LOOKUP
#endif
    *(void **)&p_finalize = dlsym(h, "finalizePythonInterpreter");
    wrapper = h;
    if (p_finalize) atexit(release_at_exit);
    return 1;
}

#ifndef VGA_FMI3
/* ---- the exported FMI 2.0 functions ---- */

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type type, fmi2String guid,
                                     fmi2String resourceLocation, const fmi2CallbackFunctions *functions,
                                     fmi2Boolean visible, fmi2Boolean loggingOn) {
    char res[4096];
    int ok;
    pthread_mutex_lock(&lock);
    ok = wrapper != NULL;
    if (!ok) {
        if (!resources_folder(resourceLocation, res, sizeof res))
            report(functions, instanceName, "cannot find the FMU's resources folder with its Python runtime "
                   "(resource location %s)", resourceLocation ? resourceLocation : "(null)");
        else
            ok = ensure_python(res, functions, instanceName) && load_wrapper(res, functions, instanceName);
    }
    pthread_mutex_unlock(&lock);
    if (!ok) return NULL;
    /* pythonfmu 0.7's wrapper strips "file://" and decodes "%20" only: a resources folder whose path
     * holds another escaped character (an accented letter, '%', '#') is not found and the wrapper calls
     * through a null class (a crash). Hand it the decoded path behind "file://", which it reads as is. */
    static __thread char uri[4096 + 8];
    if (uri_to_path(resourceLocation, res, sizeof res) && !strstr(res, "%20")) {
        snprintf(uri, sizeof uri, "file://%s", res);
        resourceLocation = uri;
    }
    return p_fmi2Instantiate(instanceName, type, guid, resourceLocation, functions, visible, loggingOn);
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    if (wrapper && c) p_fmi2FreeInstance(c);
}

#define FORWARD(ret, name, params, args) \
    EXPORT ret name params { return wrapper ? p_##name args : fmi2Error; }
FMI2_FUNCTIONS(FORWARD)

#else /* VGA_FMI3 */

/* ---- the exported FMI 3.0 functions (the rest are the jumps above) ---- */
typedef void *fmi3Instance;
typedef void (*fmi3LogMessageCallback)(void *env, int status, const char *category, const char *message);

EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

/* Start (or find) Python and load the wrapper for an instantiation with resource path resourcePath. */
static int prepare3(const char *instanceName, const char *resourcePath, void *env, fmi3LogMessageCallback log) {
    char res[4096], probe[4200];
    int ok;
    pthread_mutex_lock(&lock);
    log3 = log;
    log3_env = env;
    ok = wrapper != NULL;
    if (!ok) {
        size_t n;
        res[0] = '\0';
        if (resourcePath && !uri_to_path(resourcePath, res, sizeof res)) snprintf(res, sizeof res, "%s", resourcePath);
        n = strlen(res);
        while (n > 1 && res[n - 1] == '/') res[--n] = '\0';
        snprintf(probe, sizeof probe, "%s/" RUNTIME, res);
        if (!is_dir(probe) && !resources_folder(NULL, res, sizeof res))
            report(NULL, instanceName, "cannot find the FMU's resources folder with its Python runtime "
                   "(resource path %s)", resourcePath ? resourcePath : "(null)");
        else
            ok = ensure_python(res, NULL, instanceName) && load_wrapper(res, NULL, instanceName);
    }
    log3 = NULL;
    pthread_mutex_unlock(&lock);
    return ok;
}

EXPORT fmi3Instance fmi3InstantiateCoSimulation(const char *instanceName, const char *token, const char *resourcePath,
                                                _Bool visible, _Bool loggingOn, _Bool eventModeUsed,
                                                _Bool earlyReturnAllowed, const unsigned int required[],
                                                size_t nRequired, void *env, fmi3LogMessageCallback log,
                                                void *intermediateUpdate) {
    if (!prepare3(instanceName, resourcePath, env, log)) return NULL;
    return ((fmi3Instance(*)(const char *, const char *, const char *, _Bool, _Bool, _Bool, _Bool,
                             const unsigned int[], size_t, void *, fmi3LogMessageCallback, void *))p3_cs)(
        instanceName, token, resourcePath, visible, loggingOn, eventModeUsed, earlyReturnAllowed, required, nRequired,
        env, log, intermediateUpdate);
}

EXPORT fmi3Instance fmi3InstantiateModelExchange(const char *instanceName, const char *token, const char *resourcePath,
                                                 _Bool visible, _Bool loggingOn, void *env,
                                                 fmi3LogMessageCallback log) {
    if (!prepare3(instanceName, resourcePath, env, log) || !p3_me) return NULL;
    return ((fmi3Instance(*)(const char *, const char *, const char *, _Bool, _Bool, void *,
                             fmi3LogMessageCallback))p3_me)(instanceName, token, resourcePath, visible, loggingOn,
                                                            env, log);
}

EXPORT fmi3Instance fmi3InstantiateScheduledExecution(const char *instanceName, const char *token,
                                                      const char *resourcePath, _Bool visible, _Bool loggingOn,
                                                      void *env, fmi3LogMessageCallback log, void *clockUpdate,
                                                      void *lockPreemption, void *unlockPreemption) {
    if (!prepare3(instanceName, resourcePath, env, log) || !p3_se) return NULL;
    return ((fmi3Instance(*)(const char *, const char *, const char *, _Bool, _Bool, void *, fmi3LogMessageCallback,
                             void *, void *, void *))p3_se)(instanceName, token, resourcePath, visible, loggingOn, env,
                                                            log, clockUpdate, lockPreemption, unlockPreemption);
}
#endif /* VGA_FMI3 */
