/* The instantiate / simulate / free cycle of LaminatedFin.so, for valgrind memcheck
 * (scripts/memcheck.sh): Co-Simulation and Model Exchange instances made, stepped, saved and
 * restored through FMU states (also serialized), misused (NULL arrays, unknown value
 * references, bad steps, stale FMU states, double frees), reset and freed, many times over.
 * The Co-Simulation instances get a resources directory (made here, refinement.json saying
 * the m of NUMBER_OF_EVENT_INDICATORS = 40 m + 1) as an importer passes it; the Model Exchange
 * ones a NULL location (the library then identifies m from the GUID); resources of another m
 * are refused. Exits non-zero if a call does not return what it should.
 * Usage: driver path/to/LaminatedFin.so GUID NUMBER_OF_EVENT_INDICATORS [cycles] */
#define _POSIX_C_SOURCE 200809L /* mkdtemp under -std=c99 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef void *C;
typedef int St;
typedef void (*Logger)(void *, const char *, St, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *allocate, *free, *step_finished, *env;
} Callbacks;
typedef struct {
    int new_discrete_states_needed, terminate_simulation, nominals_changed, values_changed,
        next_event_time_defined;
    double next_event_time;
} EventInfo;

enum { OK = 0, ERROR = 3 };
static int messages = 0, failures = 0;

static void logger(void *env, const char *name, St status, const char *category,
                   const char *format, ...) {
    char buf[1024];
    va_list ap;
    va_start(ap, format);
    vsnprintf(buf, sizeof buf, format, ap);
    va_end(ap);
    (void)env, (void)name, (void)status, (void)category;
    messages++;
}

static void *lib;
static void *sym(const char *name) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "missing %s\n", name);
        exit(2);
    }
    return p;
}

/* A temporary resources directory (its path in d) whose refinement.json says m; its file
 * URI in uri. */
static int resources(char *d, size_t d_size, char *uri, size_t uri_size, int m) {
    snprintf(d, d_size, "/tmp/lamfin-memcheck-XXXXXX");
    if (!mkdtemp(d)) return -1;
    char path[512];
    snprintf(path, sizeof path, "%s/refinement.json", d);
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fprintf(f, "{\"refine\": %d}\n", m);
    fclose(f);
    snprintf(uri, uri_size, "file://%s/", d);
    return 0;
}

static char dir[256], other_dir[256]; /* the temporary resources directories */

static void remove_resources(const char *d) {
    char path[512];
    if (!d[0]) return;
    snprintf(path, sizeof path, "%s/refinement.json", d);
    unlink(path);
    rmdir(d);
}

/* At exit, on every path: the temporary resources directories. */
static void cleanup(void) {
    remove_resources(dir);
    remove_resources(other_dir);
}

#define EXPECT(call, want)                                                                 \
    do {                                                                                   \
        St got_ = (call);                                                                  \
        if (got_ != (want)) {                                                              \
            fprintf(stderr, "%s:%d: %s returned %d, want %d\n", __FILE__, __LINE__, #call, \
                    got_, (want));                                                         \
            failures++;                                                                    \
        }                                                                                  \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 5) {
        fprintf(stderr,
                "usage: %s LaminatedFin.so GUID NUMBER_OF_EVENT_INDICATORS NUMBER_OF_STATES [cycles]\n",
                argv[0]);
        return 2;
    }
    /* One event indicator per film joint; the states are theta, omega, the joint angles and the
       works (the modelDescription's count, read by scripts/memcheck.sh). */
    size_t nz = (size_t)atoi(argv[3]), nx = (size_t)atoi(argv[4]);
    int cycles = argc > 5 ? atoi(argv[5]) : 10;
    if (nx > 1024 || nx < nz + 2 || nz < 41 || (nz - 1) % 40) return 2;
    int m = (int)(nz - 1) / 40;
    char uri[300], other_uri[300];
    atexit(cleanup);
    if (resources(dir, sizeof dir, uri, sizeof uri, m) ||
        resources(other_dir, sizeof other_dir, other_uri, sizeof other_uri, m + 1)) {
        perror("resources");
        return 2;
    }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    const char *guid = argv[2];
    C (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int) =
        sym("fmi2Instantiate");
    void (*free_instance)(C) = sym("fmi2FreeInstance");
    St (*setup)(C, int, double, double, int, double) = sym("fmi2SetupExperiment");
    St (*enter_init)(C) = sym("fmi2EnterInitializationMode");
    St (*exit_init)(C) = sym("fmi2ExitInitializationMode");
    St (*terminate)(C) = sym("fmi2Terminate");
    St (*reset)(C) = sym("fmi2Reset");
    St (*get_real)(C, const unsigned *, size_t, double *) = sym("fmi2GetReal");
    St (*set_real)(C, const unsigned *, size_t, const double *) = sym("fmi2SetReal");
    St (*do_step)(C, double, double, int) = sym("fmi2DoStep");
    St (*get_state)(C, C *) = sym("fmi2GetFMUstate");
    St (*set_state)(C, C) = sym("fmi2SetFMUstate");
    St (*free_state)(C, C *) = sym("fmi2FreeFMUstate");
    St (*state_size)(C, C, size_t *) = sym("fmi2SerializedFMUstateSize");
    St (*serialize)(C, C, char *, size_t) = sym("fmi2SerializeFMUstate");
    St (*deserialize)(C, const char *, size_t, C *) = sym("fmi2DeSerializeFMUstate");
    St (*set_debug_logging)(C, int, size_t, const char *const *) = sym("fmi2SetDebugLogging");
    St (*new_discrete)(C, EventInfo *) = sym("fmi2NewDiscreteStates");
    St (*enter_ct)(C) = sym("fmi2EnterContinuousTimeMode");
    St (*get_states)(C, double *, size_t) = sym("fmi2GetContinuousStates");
    St (*set_states)(C, const double *, size_t) = sym("fmi2SetContinuousStates");
    St (*get_derivatives)(C, double *, size_t) = sym("fmi2GetDerivatives");
    St (*get_indicators)(C, double *, size_t) = sym("fmi2GetEventIndicators");
    St (*set_time)(C, double) = sym("fmi2SetTime");
    St (*directional)(C, const unsigned *, size_t, const unsigned *, size_t, const double *,
                      double *) = sym("fmi2GetDirectionalDerivative");

    Callbacks cb = {logger, NULL, NULL, NULL, NULL};
    /* Value references (modelDescription.xml; scripts/memcheck.sh checks them): 0..24 real
     * parameters, 25 the integrator enumeration, 26 tau_A, 27 swim_speed, 28 theta, 29 omega,
     * then outputs; a block of 64 reals from 26 is read back. */
    unsigned vrs[64];
    for (unsigned k = 0; k < 64; k++) vrs[k] = 26 + k;
    double values[64];
    const unsigned tau_a = 26, theta = 28;
    const char *all[] = {"logEvents", "logStatusWarning", "logStatusError", "logAll"};

    for (int cycle = 0; cycle < cycles; cycle++) {
        /* Refused instantiations allocate nothing that survives. */
        if (instantiate("x", 1, "{wrong}", NULL, &cb, 0, 0)) failures++;
        if (instantiate("x", 9, guid, NULL, &cb, 0, 0)) failures++;
        if (instantiate("x", 1, guid, "http://nowhere/", &cb, 0, 0)) failures++;
        if (instantiate("x", 1, guid, NULL, NULL, 0, 0)) failures++;
        if (instantiate("x", 1, guid, other_uri, &cb, 0, 0)) failures++; /* m + 1's resources */

        /* Co-Simulation. */
        C cs = instantiate("cs", 1, guid, uri, &cb, 0, cycle % 2);
        if (!cs) return 3;
        EXPECT(set_debug_logging(cs, 1, 4, all), OK);
        EXPECT(setup(cs, 0, 0.0, 0.0, 0, 0.0), OK);
        EXPECT(enter_init(cs), OK);
        EXPECT(exit_init(cs), OK);
        double t = 0.0, h = 1e-3;
        C saved = NULL;
        for (int k = 0; k < 20; k++) {
            double tau = k < 10 ? 0.03 : -0.03;
            EXPECT(set_real(cs, &tau_a, 1, &tau), OK);
            EXPECT(do_step(cs, t, h, 1), OK);
            t += h;
            EXPECT(get_real(cs, vrs, 64, values), OK);
            if (k == 5) EXPECT(get_state(cs, &saved), OK);
            if (k == 12) EXPECT(get_state(cs, &saved), OK); /* overwrites in place */
        }
        size_t n = 0;
        EXPECT(state_size(cs, saved, &n), OK);
        char *bytes = malloc(n);
        EXPECT(serialize(cs, saved, bytes, n), OK);
        C copy = NULL;
        EXPECT(deserialize(cs, bytes, n, &copy), OK);
        EXPECT(deserialize(cs, bytes, n / 2, &copy), ERROR); /* truncated */
        EXPECT(do_step(cs, 0.0, h, 1), ERROR); /* Error; the FMU state leads back */
        EXPECT(set_state(cs, copy), OK);
        EXPECT(do_step(cs, 0.013, h, 1), OK);
        /* Misuse: each an fmi2Error, then back through the saved state. */
        EXPECT(get_real(cs, NULL, 3, values), ERROR);
        EXPECT(set_state(cs, saved), OK);
        unsigned bad = 99999;
        EXPECT(get_real(cs, &bad, 1, values), ERROR);
        EXPECT(set_state(cs, saved), OK);
        EXPECT(do_step(cs, 0.5, h, 1), ERROR);
        EXPECT(do_step(cs, 0.013, -h, 1), ERROR);
        EXPECT(set_state(cs, saved), OK);
        double nan = 0.0 / 0.0;
        EXPECT(set_real(cs, &tau_a, 1, &nan), ERROR);
        EXPECT(reset(cs), OK);
        C stale = copy;
        EXPECT(free_state(cs, &copy), OK);
        EXPECT(set_state(cs, stale), ERROR); /* freed state: refused, not read */
        EXPECT(free_state(cs, &saved), OK);
        free(bytes);
        EXPECT(reset(cs), OK);
        EXPECT(setup(cs, 0, 0.0, 0.0, 0, 0.0), OK);
        EXPECT(enter_init(cs), OK);
        EXPECT(exit_init(cs), OK);
        EXPECT(do_step(cs, 0.0, h, 1), OK);
        EXPECT(terminate(cs), OK);
        EXPECT(get_real(cs, &theta, 1, values), OK);
        /* An FMU state left unfreed at fmi2FreeInstance is the importer's leak, not ours:
         * every state is freed above. */
        free_instance(cs);
        free_instance(cs); /* twice: refused */
        free_instance(NULL);

        /* Model Exchange: explicit Euler over fmi2GetDerivatives. */
        C me = instantiate("me", 0, guid, NULL, &cb, 0, 0);
        if (!me) return 3;
        EXPECT(setup(me, 0, 0.0, 0.0, 0, 0.0), OK);
        EXPECT(enter_init(me), OK);
        EXPECT(exit_init(me), OK);
        EventInfo info;
        EXPECT(new_discrete(me, &info), OK);
        EXPECT(enter_ct(me), OK);
        double x[1024], dx[1024], z[1024];
        EXPECT(get_states(me, x, nx), OK);
        for (int k = 0; k < 20; k++) {
            EXPECT(set_time(me, k * 1e-4), OK);
            EXPECT(set_states(me, x, nx), OK);
            EXPECT(get_derivatives(me, dx, nx), OK);
            EXPECT(get_indicators(me, z, nz), OK);
            for (size_t i = 0; i < nx; i++) x[i] += 1e-4 * dx[i];
        }
        unsigned known = theta;
        double seed = 1.0, out = 0.0;
        EXPECT(get_real(me, vrs, 64, values), OK);
        EXPECT(directional(me, &theta, 1, &known, 1, &seed, &out), OK);
        EXPECT(get_derivatives(me, dx, nx - 1), ERROR);
        EXPECT(reset(me), OK);
        free_instance(me);
    }
    /* No dlclose: the library's process-wide caches (the variable tables and GUIDs, built
     * once per refinement) stay reachable, so memcheck's "definitely lost" counts only what a
     * cycle fails to free. */
    printf("driver: %d cycles, %d messages logged, %d failures\n", cycles, messages, failures);
    return failures ? 1 : 0;
}
