/*
 * FMI 2.0 status shim around the pythonfmu export library.
 *
 * pythonfmu 0.7.0 turns every Python exception into fmi2Fatal (and releases
 * the Python instance), and it cannot return fmi2Warning or fmi2Error.  This
 * library exports the fmi2 functions, forwards each call to the pythonfmu
 * library next to it, and returns the worse of the status the pythonfmu call
 * returned and the worst status the Python slave logged during that call.  So
 * a slave that logs with Fmi2Status.error and returns normally yields fmi2Error
 * with its instance intact (a master may then reset it or restore a state).
 *
 * It also forwards warning, error and fatal messages to the host even when
 * debug logging is off (pythonfmu drops every message unless it is on).
 *
 * build_fmu.py compiles it: cc -shared -fPIC -O2 -I<fmi2 headers> -DINNER_LIB='"X.so"' ... -ldl
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#ifndef INNER_LIB
#error "define INNER_LIB, the file name of the pythonfmu library beside this one"
#endif

typedef struct {
    fmi2GetTypesPlatformTYPE* GetTypesPlatform;
    fmi2GetVersionTYPE* GetVersion;
    fmi2InstantiateTYPE* Instantiate;
    fmi2FreeInstanceTYPE* FreeInstance;
    fmi2SetupExperimentTYPE* SetupExperiment;
    fmi2EnterInitializationModeTYPE* EnterInitializationMode;
    fmi2ExitInitializationModeTYPE* ExitInitializationMode;
    fmi2TerminateTYPE* Terminate;
    fmi2ResetTYPE* Reset;
    fmi2GetRealTYPE* GetReal;
    fmi2GetIntegerTYPE* GetInteger;
    fmi2GetBooleanTYPE* GetBoolean;
    fmi2GetStringTYPE* GetString;
    fmi2SetRealTYPE* SetReal;
    fmi2SetIntegerTYPE* SetInteger;
    fmi2SetBooleanTYPE* SetBoolean;
    fmi2SetStringTYPE* SetString;
    fmi2GetFMUstateTYPE* GetFMUstate;
    fmi2SetFMUstateTYPE* SetFMUstate;
    fmi2FreeFMUstateTYPE* FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE* SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE* SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE* DeSerializeFMUstate;
    fmi2GetDirectionalDerivativeTYPE* GetDirectionalDerivative;
    fmi2SetRealInputDerivativesTYPE* SetRealInputDerivatives;
    fmi2GetRealOutputDerivativesTYPE* GetRealOutputDerivatives;
    fmi2DoStepTYPE* DoStep;
    fmi2CancelStepTYPE* CancelStep;
    fmi2GetStatusTYPE* GetStatus;
    fmi2GetRealStatusTYPE* GetRealStatus;
    fmi2GetIntegerStatusTYPE* GetIntegerStatus;
    fmi2GetBooleanStatusTYPE* GetBooleanStatus;
    fmi2GetStringStatusTYPE* GetStringStatus;
} InnerApi;

static InnerApi inner;
static int inner_loaded = 0;
static char inner_error[8192];
static pthread_mutex_t inner_mutex = PTHREAD_MUTEX_INITIALIZER;

typedef struct Shim {
    fmi2Component inner_c;        /* the pythonfmu component */
    fmi2CallbackFunctions host;   /* the host's callbacks (copied) */
    fmi2CallbackFunctions mine;   /* what the pythonfmu component gets */
    fmi2Boolean logging_on;       /* the host's debug-logging switch */
    size_t n_categories;
    char** categories;
    fmi2Status worst;             /* worst status logged during the current call */
    struct Shim* next;            /* list of live instances */
} Shim;

static Shim* live_instances = NULL;

static void free_categories(Shim* s);

/* At exit (or when this library is unloaded) free the instances the host left alive:
 * pythonfmu finalises Python when its library is unloaded, and doing so with live
 * instances and numpy loaded corrupts the heap. Skipped when the host's Python has
 * already been finalised (a Python host exiting): then nothing can be freed safely. */
static void free_live_instances(void)
{
    typedef int IsInitializedFn(void);
    IsInitializedFn* is_initialized = (IsInitializedFn*)dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    Shim* s;
    pthread_mutex_lock(&inner_mutex);
    s = live_instances;
    live_instances = NULL;
    pthread_mutex_unlock(&inner_mutex);
    if (!is_initialized || !is_initialized()) return;
    while (s) {
        Shim* next = s->next;
        inner.FreeInstance(s->inner_c);
        free_categories(s);
        free(s);
        s = next;
    }
}

static int load_inner(void)
{
    int ok;
    pthread_mutex_lock(&inner_mutex);
    if (!inner_loaded) {
        Dl_info info;
        char path[4096];
        void* h;
        inner_error[0] = '\0';
        if (!dladdr((void*)&load_inner, &info) || !info.dli_fname) {
            snprintf(inner_error, sizeof inner_error, "cannot locate the shim library");
            goto done;
        }
        snprintf(path, sizeof path, "%s", info.dli_fname);
        {
            char* slash = strrchr(path, '/');
            size_t dir_len = slash ? (size_t)(slash - path + 1) : 0;
            snprintf(path + dir_len, sizeof path - dir_len, "%s", INNER_LIB);
        }
        h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        if (!h) {
            snprintf(inner_error, sizeof inner_error,
                     "cannot load %s: %s (the pythonfmu binary needs libpython loaded "
                     "globally, e.g. LD_PRELOAD=<LIBDIR>/libpython3.x.so)", path, dlerror());
            goto done;
        }
#define LOAD(name) \
        if (!(inner.name = (fmi2##name##TYPE*)dlsym(h, "fmi2" #name))) { \
            snprintf(inner_error, sizeof inner_error, "%s lacks fmi2" #name, path); goto done; }
        LOAD(GetTypesPlatform) LOAD(GetVersion) LOAD(Instantiate) LOAD(FreeInstance)
        LOAD(SetupExperiment) LOAD(EnterInitializationMode) LOAD(ExitInitializationMode)
        LOAD(Terminate) LOAD(Reset) LOAD(GetReal) LOAD(GetInteger) LOAD(GetBoolean)
        LOAD(GetString) LOAD(SetReal) LOAD(SetInteger) LOAD(SetBoolean) LOAD(SetString)
        LOAD(GetFMUstate) LOAD(SetFMUstate) LOAD(FreeFMUstate) LOAD(SerializedFMUstateSize)
        LOAD(SerializeFMUstate) LOAD(DeSerializeFMUstate) LOAD(GetDirectionalDerivative)
        LOAD(SetRealInputDerivatives) LOAD(GetRealOutputDerivatives) LOAD(DoStep)
        LOAD(CancelStep) LOAD(GetStatus) LOAD(GetRealStatus) LOAD(GetIntegerStatus)
        LOAD(GetBooleanStatus) LOAD(GetStringStatus)
#undef LOAD
        inner_loaded = 1;  /* never unloaded: pythonfmu keeps the interpreter alive */
        atexit(free_live_instances);
    }
done:
    ok = inner_loaded;
    pthread_mutex_unlock(&inner_mutex);
    return ok;
}

static int category_enabled(const Shim* s, fmi2String category)
{
    size_t i;
    if (s->n_categories == 0) return 1;
    for (i = 0; i < s->n_categories; i++) {
        if (category && strcmp(s->categories[i], category) == 0) return 1;
    }
    return 0;
}

static void shim_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    Shim* s = (Shim*)env;
    if (status > s->worst) s->worst = status;
    if (!s->host.logger) return;
    if (status >= fmi2Warning || (s->logging_on && category_enabled(s, category))) {
        /* pythonfmu passes the text as the format string with no arguments, and
         * hosts that cannot read varargs (ctypes, e.g. fmpy) show it as is: keep
         * that convention (the slave's messages contain no '%'). */
        s->host.logger(s->host.componentEnvironment, name, status,
                       category ? category : "", message ? message : "");
    }
}

static fmi2Status combine(Shim* s, fmi2Status returned)
{
    fmi2Status logged = s->worst;
    /* a logged fmi2Discard means nothing outside doStep */
    if (logged == fmi2Discard) logged = fmi2Warning;
    return returned > logged ? returned : logged;
}

#define SHIM_CALL(call) \
    do { Shim* s = (Shim*)c; s->worst = fmi2OK; return combine(s, (call)); } while (0)
#define INNER(c) (((Shim*)(c))->inner_c)

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions* functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    Shim* s;
    if (!load_inner()) {
        if (functions && functions->logger) {
            functions->logger(functions->componentEnvironment, instanceName, fmi2Fatal,
                              "logStatusFatal", inner_error);
        }
        return NULL;
    }
    s = (Shim*)calloc(1, sizeof(Shim));
    if (!s) return NULL;
    if (functions) s->host = *functions;
    s->mine = s->host;
    s->mine.logger = shim_logger;
    s->mine.componentEnvironment = s;
    s->mine.stepFinished = NULL;
    s->logging_on = loggingOn;
    s->worst = fmi2OK;
    /* the pythonfmu component always logs to the shim, which filters */
    s->inner_c = inner.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, &s->mine,
                             visible, fmi2True);
    if (!s->inner_c) {
        free(s);
        return NULL;
    }
    pthread_mutex_lock(&inner_mutex);
    s->next = live_instances;
    live_instances = s;
    pthread_mutex_unlock(&inner_mutex);
    return s;
}

static void free_categories(Shim* s)
{
    size_t i;
    for (i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->categories);
    s->categories = NULL;
    s->n_categories = 0;
}

void fmi2FreeInstance(fmi2Component c)
{
    Shim* s = (Shim*)c;
    Shim** p;
    if (!s) return;
    pthread_mutex_lock(&inner_mutex);
    for (p = &live_instances; *p; p = &(*p)->next) {
        if (*p == s) {
            *p = s->next;
            break;
        }
    }
    pthread_mutex_unlock(&inner_mutex);
    inner.FreeInstance(s->inner_c);
    free_categories(s);
    free(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    Shim* s = (Shim*)c;
    size_t i;
    free_categories(s);
    s->logging_on = loggingOn;
    if (nCategories > 0 && categories) {
        s->categories = (char**)calloc(nCategories, sizeof(char*));
        if (!s->categories) return fmi2Error;
        for (i = 0; i < nCategories; i++) {
            s->categories[i] = strdup(categories[i] ? categories[i] : "");
        }
        s->n_categories = nCategories;
    }
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{ SHIM_CALL(inner.SetupExperiment(INNER(c), toleranceDefined, tolerance, startTime,
                                  stopTimeDefined, stopTime)); }
fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{ SHIM_CALL(inner.EnterInitializationMode(INNER(c))); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{ SHIM_CALL(inner.ExitInitializationMode(INNER(c))); }
fmi2Status fmi2Terminate(fmi2Component c) { SHIM_CALL(inner.Terminate(INNER(c))); }
fmi2Status fmi2Reset(fmi2Component c) { SHIM_CALL(inner.Reset(INNER(c))); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{ SHIM_CALL(inner.GetReal(INNER(c), vr, nvr, value)); }
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{ SHIM_CALL(inner.GetInteger(INNER(c), vr, nvr, value)); }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{ SHIM_CALL(inner.GetBoolean(INNER(c), vr, nvr, value)); }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{ SHIM_CALL(inner.GetString(INNER(c), vr, nvr, value)); }
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{ SHIM_CALL(inner.SetReal(INNER(c), vr, nvr, value)); }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{ SHIM_CALL(inner.SetInteger(INNER(c), vr, nvr, value)); }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{ SHIM_CALL(inner.SetBoolean(INNER(c), vr, nvr, value)); }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{ SHIM_CALL(inner.SetString(INNER(c), vr, nvr, value)); }

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state)
{ SHIM_CALL(inner.GetFMUstate(INNER(c), state)); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{ SHIM_CALL(inner.SetFMUstate(INNER(c), state)); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state)
{ SHIM_CALL(inner.FreeFMUstate(INNER(c), state)); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t* size)
{ SHIM_CALL(inner.SerializedFMUstateSize(INNER(c), state, size)); }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{ SHIM_CALL(inner.SerializeFMUstate(INNER(c), state, bytes, size)); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate* state)
{ SHIM_CALL(inner.DeSerializeFMUstate(INNER(c), bytes, size, state)); }

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{ SHIM_CALL(inner.GetDirectionalDerivative(INNER(c), vUnknown_ref, nUnknown, vKnown_ref, nKnown,
                                           dvKnown, dvUnknown)); }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{ SHIM_CALL(inner.SetRealInputDerivatives(INNER(c), vr, nvr, order, value)); }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{ SHIM_CALL(inner.GetRealOutputDerivatives(INNER(c), vr, nvr, order, value)); }
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{ SHIM_CALL(inner.DoStep(INNER(c), currentCommunicationPoint, communicationStepSize,
                         noSetFMUStatePriorToCurrentPoint)); }
fmi2Status fmi2CancelStep(fmi2Component c) { SHIM_CALL(inner.CancelStep(INNER(c))); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Status* value)
{ SHIM_CALL(inner.GetStatus(INNER(c), s_, value)); }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Real* value)
{ SHIM_CALL(inner.GetRealStatus(INNER(c), s_, value)); }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Integer* value)
{ SHIM_CALL(inner.GetIntegerStatus(INNER(c), s_, value)); }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s_, fmi2Boolean* value)
{ SHIM_CALL(inner.GetBooleanStatus(INNER(c), s_, value)); }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s_, fmi2String* value)
{ SHIM_CALL(inner.GetStringStatus(INNER(c), s_, value)); }
