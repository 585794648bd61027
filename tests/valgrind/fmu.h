/* Loading an FMI 2.0 Co-Simulation binary and the few calls the valgrind programs need.
   Plain C from the FMI 2.0 standard's types, no FMU-specific code. */
#ifndef VALGRIND_FMU_H
#define VALGRIND_FMU_H

#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    void *so;
    fmi2Component (*instantiate)(const char *, fmi2Type, const char *, const char *,
                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    void (*free_instance)(fmi2Component);
    fmi2Status (*setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*enter_init)(fmi2Component);
    fmi2Status (*exit_init)(fmi2Component);
    fmi2Status (*terminate)(fmi2Component);
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
    fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
    fmi2Status (*do_step)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*get_state)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*set_state)(fmi2Component, fmi2FMUstate);
    fmi2Status (*free_state)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*state_size)(fmi2Component, fmi2FMUstate, size_t *);
    fmi2Status (*serialize)(fmi2Component, fmi2FMUstate, fmi2Byte *, size_t);
    fmi2Status (*deserialize)(fmi2Component, const fmi2Byte *, size_t, fmi2FMUstate *);
} Fmu;

static void fmu_logger(void *env, const char *name, fmi2Status status, const char *category,
                       const char *message, ...) {
    (void)env;
    if (status < fmi2Warning) return;
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "[%s %s %d] ", name, category, (int)status);
    vfprintf(stderr, message, ap);
    fputc('\n', stderr);
    va_end(ap);
}

static const fmi2CallbackFunctions fmu_callbacks = {fmu_logger, calloc, free, NULL, NULL};

static void *fmu_sym(void *so, const char *name) {
    void *p = dlsym(so, name);
    if (!p) {
        fprintf(stderr, "missing %s\n", name);
        exit(2);
    }
    return p;
}

/* Loads `path`; exits with 2 if it cannot. */
static Fmu fmu_load(const char *path) {
    Fmu f;
    f.so = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!f.so) {
        fprintf(stderr, "dlopen %s: %s\n", path, dlerror());
        exit(2);
    }
    *(void **)&f.instantiate = fmu_sym(f.so, "fmi2Instantiate");
    *(void **)&f.free_instance = fmu_sym(f.so, "fmi2FreeInstance");
    *(void **)&f.setup = fmu_sym(f.so, "fmi2SetupExperiment");
    *(void **)&f.enter_init = fmu_sym(f.so, "fmi2EnterInitializationMode");
    *(void **)&f.exit_init = fmu_sym(f.so, "fmi2ExitInitializationMode");
    *(void **)&f.terminate = fmu_sym(f.so, "fmi2Terminate");
    *(void **)&f.get_real = fmu_sym(f.so, "fmi2GetReal");
    *(void **)&f.set_real = fmu_sym(f.so, "fmi2SetReal");
    *(void **)&f.do_step = fmu_sym(f.so, "fmi2DoStep");
    *(void **)&f.get_state = fmu_sym(f.so, "fmi2GetFMUstate");
    *(void **)&f.set_state = fmu_sym(f.so, "fmi2SetFMUstate");
    *(void **)&f.free_state = fmu_sym(f.so, "fmi2FreeFMUstate");
    *(void **)&f.state_size = fmu_sym(f.so, "fmi2SerializedFMUstateSize");
    *(void **)&f.serialize = fmu_sym(f.so, "fmi2SerializeFMUstate");
    *(void **)&f.deserialize = fmu_sym(f.so, "fmi2DeSerializeFMUstate");
    return f;
}

/* Instantiates and initialises at t = 0; exits with 1 on any refusal. */
static fmi2Component fmu_start(const Fmu *f, const char *name, const char *guid) {
    fmi2Component c = f->instantiate(name, fmi2CoSimulation, guid, NULL, &fmu_callbacks, 0, 0);
    if (!c || f->setup(c, 0, 0.0, 0.0, 0, 0.0) > fmi2Warning || f->enter_init(c) > fmi2Warning ||
        f->exit_init(c) > fmi2Warning) {
        fprintf(stderr, "%s: instantiation or initialisation refused\n", name);
        exit(1);
    }
    return c;
}

#define FMU_CHECK(call)                                                         \
    do {                                                                        \
        fmi2Status s_ = (call);                                                 \
        if (s_ > fmi2Warning) {                                                 \
            fprintf(stderr, "%s:%d: %s returned %d\n", __FILE__, __LINE__, #call, \
                    (int)s_);                                                   \
            exit(1);                                                            \
        }                                                                       \
    } while (0)

/* Parses "a:b,c:d" into pairs; returns their number. */
static inline size_t fmu_pairs(const char *s, fmi2ValueReference *from, fmi2ValueReference *to,
                        size_t max) {
    size_t n = 0;
    while (*s && n < max) {
        char *end;
        from[n] = (fmi2ValueReference)strtoul(s, &end, 10);
        if (*end != ':') break;
        to[n] = (fmi2ValueReference)strtoul(end + 1, &end, 10);
        n++;
        s = *end == ',' ? end + 1 : end;
    }
    return n;
}

#endif
