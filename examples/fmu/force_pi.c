/* force_pi.c: examples/controllers/force_pi.py's integral force controller as an FMI 2.0
 * co-simulation FMU, written against the standard's C API without its headers (the
 * types below are the standard's). The tool's pose is held by a Cartesian spring and
 * damper through the Jacobian transpose; in contact, the force along the inward normal
 * is driven to f_d by feed-forward plus integral action. One doStep is one control
 * period: the inputs set before it are the observation, the outputs read after it the
 * torques. python3 examples/fmu/build.py builds force_pi.fmu. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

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
typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))

/* Value references, as modelDescription.xml numbers them. */
enum {
    P_K, P_D, P_KR, P_DR, P_KI, P_DN, P_NX, P_NY, P_NZ, /* parameters 0..8 */
    I_WRENCH = 9,       /* wrench[1..6]: 9..14 */
    I_DEPTH = 15, I_FD = 16, I_CONTACT = 17,
    I_P = 18,           /* p[1..3]: 18..20 */
    I_R = 21,           /* R[1..9], row-major world from tool: 21..29 */
    I_V = 30,           /* v[1..6], twist linear then angular: 30..35 */
    I_J = 36,           /* J[1..18], 6 rows of 3: 36..53 */
    I_BIAS = 54,        /* bias[1..3]: 54..56 */
    O_TAU = 57,         /* tau[1..3]: 57..59 */
    O_INTEGRAL = 60,
    P_FAULT = 61,       /* 0 sound; 1 aborts the process, 2 returns fmi2Error ... */
    P_FAULT_FORCE = 62, /* ... once the sensed normal force exceeds this, N */
    P_REFUSE_RESET = 63, /* 1: fmi2Reset returns fmi2Error (the importer must instantiate anew) */
    N_VARS = 64
};

typedef struct {
    double v[N_VARS];
    double start_p[3], start_r[9];
    int started;
    double time;
} Instance;

static const double defaults[9] = {2000.0, 60.0, 50.0, 5.0, 4.0, 60.0, 0.0, 0.0, -1.0};
static const double no_fault_force = 1e300;

static void reset_instance(Instance *s) {
    memset(s, 0, sizeof *s);
    memcpy(s->v, defaults, sizeof defaults);
    s->v[I_CONTACT] = NAN;
    s->v[P_FAULT_FORCE] = no_fault_force;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi2OK;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)name; (void)guid; (void)resources; (void)cb; (void)visible; (void)logging;
    if (type != fmi2CoSimulation) return NULL;
    Instance *s = malloc(sizeof *s);
    if (s) reset_instance(s);
    return s;
}
EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                                      fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tol_defined; (void)tol; (void)stop_defined; (void)stop;
    ((Instance *)c)->time = start;
    return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    if (((Instance *)c)->v[P_REFUSE_RESET] == 1.0) return fmi2Error;
    reset_instance(c); /* as instantiated: the parameters back at their start values */
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Instance *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS) return fmi2Error;
        value[i] = s->v[vr[i]];
    }
    return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Instance *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS || vr[i] == O_TAU || vr[i] == O_TAU + 1 || vr[i] == O_TAU + 2 || vr[i] == O_INTEGRAL)
            return fmi2Error; /* outputs are not set */
        s->v[vr[i]] = value[i];
    }
    return fmi2OK;
}

/* One control period: force_pi.py's update, line for line. */
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean discard) {
    (void)discard;
    Instance *s = c;
    double *v = s->v;
    const double *p = v + I_P, *R = v + I_R, *tw = v + I_V, *J = v + I_J, *w = v + I_WRENCH;
    const double n[3] = {v[P_NX], v[P_NY], v[P_NZ]};
    if (!s->started) {
        memcpy(s->start_p, p, sizeof s->start_p);
        memcpy(s->start_r, R, sizeof s->start_r);
        s->started = 1;
    }
    double f[3];
    for (int i = 0; i < 3; i++) {
        double target = s->start_p[i] + v[I_DEPTH] * n[i];
        f[i] = v[P_K] * (target - p[i]) - v[P_D] * tw[i];
    }
    if (v[I_CONTACT] == v[I_CONTACT]) { /* not NaN: in contact */
        double fw[3], f_s = 0.0, vn = 0.0, along = 0.0;
        for (int i = 0; i < 3; i++) fw[i] = R[3 * i] * w[0] + R[3 * i + 1] * w[1] + R[3 * i + 2] * w[2];
        for (int i = 0; i < 3; i++) f_s += fw[i] * n[i];
        if (f_s > v[P_FAULT_FORCE] && v[P_FAULT] == 1.0) abort();
        if (f_s > v[P_FAULT_FORCE] && v[P_FAULT] == 2.0) return fmi2Error;
        v[O_INTEGRAL] += v[P_KI] * (v[I_FD] - f_s) * h;
        for (int i = 0; i < 3; i++) vn += tw[i] * n[i];
        double push = v[I_FD] + v[O_INTEGRAL] - v[P_DN] * vn;
        for (int i = 0; i < 3; i++) along += f[i] * n[i];
        for (int i = 0; i < 3; i++) f[i] += (push - along) * n[i];
    }
    double e[3], wrench[6];
    for (int i = 0; i < 3; i++) {
        int a = (i + 1) % 3, b = (i + 2) % 3;
        double sum = 0.0;
        for (int k = 0; k < 3; k++) sum += R[3 * a + k] * s->start_r[3 * b + k] - R[3 * b + k] * s->start_r[3 * a + k];
        e[i] = 0.5 * sum;
    }
    for (int i = 0; i < 3; i++) {
        wrench[i] = f[i];
        wrench[3 + i] = v[P_KR] * e[i] - v[P_DR] * tw[3 + i];
    }
    for (int j = 0; j < 3; j++) {
        double tau = 0.0;
        for (int r = 0; r < 6; r++) tau += J[3 * r + j] * wrench[r];
        v[O_TAU + j] = v[I_BIAS + j] + tau;
    }
    s->time = t + h;
    return fmi2OK;
}

/* The rest of the API: what this FMU does not have. */
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)c; (void)s; (void)n; return fmi2Error; }
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)c; (void)s; (void)b; (void)n; return fmi2Error; }
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)c; (void)b; (void)n; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) { (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz; return fmi2Error; }
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) { (void)c; (void)vr; (void)n; (void)o; (void)v; return fmi2Error; }
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) { (void)c; (void)vr; (void)n; (void)o; (void)v; return fmi2Error; }
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
